// SPDX-License-Identifier: MIT
// sora::sim::chip — fault injection in front of a chip model.
#include "sora/sim/chip/fault_injector.hpp"

namespace sora::sim::chip {

Status FaultInjector::before(std::uint64_t index, std::uint8_t reg) {
  for (std::size_t i = 0; i < count_; ++i) {
    if (faults_[i].kind == Kind::reset && faults_[i].index == index) {
      chip_.power_on_reset();
      ++fired_;
    }
  }
  for (std::size_t i = 0; i < count_; ++i) {
    const Fault& f = faults_[i];
    const bool hit = (f.kind == Kind::fail_one && f.index == index) ||
                     (f.kind == Kind::fail_from && index >= f.index) ||
                     (f.kind == Kind::nack_register && f.reg == reg);
    if (hit) {
      ++fired_;
      return f.status;
    }
  }
  return Status::ok;
}

void FaultInjector::corrupt(std::uint64_t index, std::uint8_t* data, std::size_t n) {
  for (std::size_t i = 0; i < count_; ++i) {
    const Fault& f = faults_[i];
    if (f.kind == Kind::corrupt && f.index == index && f.data_byte < n) {
      data[f.data_byte] = static_cast<std::uint8_t>(data[f.data_byte] ^ f.xor_mask);
      ++fired_;
    }
  }
}

Status FaultInjector::do_transfer(port::ConstByteSpan tx, port::ByteSpan rx) {
  const std::uint64_t index = next_index_++;
  const WireFormat& w = chip_.wire();
  const auto reg = static_cast<std::uint8_t>(tx[0] & ~(w.spi_read_bit | w.spi_multi_byte_bit));
  const Status s = before(index, reg);
  if (s != Status::ok) return s;
  const bool is_read = (tx[0] & w.spi_read_bit) != 0;
  const std::size_t first = 1u + (is_read ? w.spi_dummy_bytes : 0u);
  if (is_read) {
    const Status r = chip_.transfer(tx, rx);
    if (r == Status::ok && first < rx.size()) corrupt(index, rx.data() + first, rx.size() - first);
    return r;
  }
  // A write: corrupt what the chip receives, on a copy (tx is the caller's).
  std::uint8_t frame[1 + port::SpiRegisterBus::max_burst_bytes + 8] = {};
  if (tx.size() > sizeof frame) return chip_.transfer(tx, rx);
  for (std::size_t i = 0; i < tx.size(); ++i) frame[i] = tx[i];
  if (first < tx.size()) corrupt(index, frame + first, tx.size() - first);
  return chip_.transfer(port::ConstByteSpan(frame, tx.size()), rx);
}

Status FaultInjector::do_write_read(std::uint8_t address_7bit, port::ConstByteSpan tx,
                                    port::ByteSpan rx) {
  const std::uint64_t index = next_index_++;
  const auto reg = static_cast<std::uint8_t>(tx[0] & ~chip_.wire().i2c_auto_increment_bit);
  const Status s = before(index, reg);
  if (s != Status::ok) return s;
  if (!rx.empty()) {
    const Status r = chip_.write_read(address_7bit, tx, rx);
    if (r == Status::ok) corrupt(index, rx.data(), rx.size());
    return r;
  }
  std::uint8_t frame[1 + port::I2cRegisterBus::max_write_bytes + 8] = {};
  if (tx.size() > sizeof frame) return chip_.write_read(address_7bit, tx, rx);
  for (std::size_t i = 0; i < tx.size(); ++i) frame[i] = tx[i];
  if (tx.size() > 1) corrupt(index, frame + 1, tx.size() - 1);
  return chip_.write_read(address_7bit, port::ConstByteSpan(frame, tx.size()), rx);
}

}  // namespace sora::sim::chip
