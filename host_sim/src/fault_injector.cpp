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

void FaultInjector::corrupt(std::uint64_t index, std::uint8_t* data, std::size_t n,
                            std::size_t first_data_byte) {
  for (std::size_t i = 0; i < count_; ++i) {
    const Fault& f = faults_[i];
    if (f.kind == Kind::corrupt && f.index == index && f.data_byte >= first_data_byte &&
        f.data_byte - first_data_byte < n) {
      std::uint8_t& b = data[f.data_byte - first_data_byte];
      b = static_cast<std::uint8_t>(b ^ f.xor_mask);
      ++fired_;
    }
  }
}

bool FaultInjector::corrupts(std::uint64_t index) const {
  for (std::size_t i = 0; i < count_; ++i) {
    if (faults_[i].kind == Kind::corrupt && faults_[i].index == index) return true;
  }
  return false;
}

std::size_t FaultInjector::cut_to(std::uint64_t index, std::size_t n) {
  std::size_t moved = n;
  for (std::size_t i = 0; i < count_; ++i) {
    const Fault& f = faults_[i];
    if (f.kind == Kind::cut && f.index == index && f.data_byte < moved) {
      moved = f.data_byte;
      ++fired_;
    }
  }
  return moved;
}

Status FaultInjector::do_transact(port::ConstByteSpan header, port::ConstByteSpan tx_payload,
                                  port::ByteSpan rx_payload) {
  const std::uint64_t index = next_index_++;
  const WireFormat& w = chip_.wire();
  const auto reg = static_cast<std::uint8_t>(header[0] & ~(w.spi_read_bit | w.spi_multi_byte_bit));
  SORA_TRY(before(index, reg));
  const std::size_t h = header.size();
  const std::size_t n = tx_payload.size() + rx_payload.size();
  const std::size_t moved = cut_to(index, n);
  if (moved == 0) return Status::data_loss;  // cut after the header: the chip saw nothing
  const Status done = moved < n ? Status::data_loss : Status::ok;
  // Data byte k sits at chip-select position first + k (see ChipModel's
  // "Wire framing"); position p >= h is payload byte p - h.
  const bool is_read = (header[0] & w.spi_read_bit) != 0;
  const std::size_t first = 1u + (is_read ? w.spi_dummy_bytes : 0u);
  if (!rx_payload.empty()) {
    const port::ByteSpan rx = rx_payload.first(moved);
    SORA_TRY(chip_.transact(header, port::ConstByteSpan(), rx));
    // What the caller receives is corrupted (a read); a write frame with an
    // rx payload carries no data the chip takes.
    if (is_read) {
      const std::size_t skip = first > h ? first - h : 0;  // dummy bytes in rx
      const std::size_t lost = h > first ? h - first : 0;  // data bytes under the header
      if (skip < rx.size()) corrupt(index, rx.data() + skip, rx.size() - skip, lost);
    }
    return done;
  }
  const port::ConstByteSpan tx = tx_payload.first(moved);
  // A write: corrupt what the chip receives, on a copy (the spans are the
  // caller's). A read frame's tx bytes are not data.
  std::uint8_t stream[1 + port::SpiRegisterBus::max_burst_bytes + 8];
  if (is_read || !corrupts(index) || h + moved > sizeof stream) {
    SORA_TRY(chip_.transact(header, tx, port::ByteSpan()));
    return done;
  }
  for (std::size_t i = 0; i < h; ++i) stream[i] = header[i];
  for (std::size_t i = 0; i < moved; ++i) stream[h + i] = tx[i];
  corrupt(index, stream + first, h + moved - first, 0);
  SORA_TRY(chip_.transact(port::ConstByteSpan(stream, h), port::ConstByteSpan(stream + h, moved),
                          port::ByteSpan()));
  return done;
}

Status FaultInjector::do_write_read(std::uint8_t address_7bit, port::ConstByteSpan tx,
                                    port::ByteSpan rx) {
  const std::uint64_t index = next_index_++;
  const auto reg = static_cast<std::uint8_t>(tx[0] & ~chip_.wire().i2c_auto_increment_bit);
  SORA_TRY(before(index, reg));
  // Data bytes: a read's rx, a write's tx after the sub-address.
  const std::size_t n = rx.empty() ? tx.size() - 1 : rx.size();
  const std::size_t moved = cut_to(index, n);
  if (moved == 0 && n > 0) return Status::data_loss;  // only the sub-address went out
  const Status done = moved < n ? Status::data_loss : Status::ok;
  if (!rx.empty()) {
    const port::ByteSpan part = rx.first(moved);
    SORA_TRY(chip_.write_read(address_7bit, tx, part));
    corrupt(index, part.data(), part.size(), 0);
    return done;
  }
  std::uint8_t frame[1 + port::I2cRegisterBus::max_write_bytes + 8];
  const std::size_t len = 1 + moved;
  if (!corrupts(index) || len > sizeof frame) {
    SORA_TRY(chip_.write_read(address_7bit, tx.first(len), rx));
    return done;
  }
  for (std::size_t i = 0; i < len; ++i) frame[i] = tx[i];
  corrupt(index, frame + 1, len - 1, 0);
  SORA_TRY(chip_.write_read(address_7bit, port::ConstByteSpan(frame, len), rx));
  return done;
}

}  // namespace sora::sim::chip
