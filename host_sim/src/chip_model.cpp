// SPDX-License-Identifier: MIT
// sora::sim::chip — wire framing and bursts shared by every chip model.
#include "sora/sim/chip/chip_model.hpp"

namespace sora::sim::chip {

void ChipModel::start(std::uint8_t reg, bool is_read) {
  ++transactions_;
  update(clock_.now_ns());
  begin_transaction(reg, is_read);
}

void ChipModel::read_burst(std::uint8_t reg, Increment inc, std::uint8_t* out, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    out[i] = read_register(reg);
    if (i + 1 < n) reg = next_address(reg, inc);
  }
}

void ChipModel::burst_write(std::uint8_t& reg, Increment inc, const std::uint8_t* data,
                            std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    write_register(reg, data[i]);
    reg = next_address(reg, inc);
  }
}

Status ChipModel::read_registers(std::uint8_t reg, port::ByteSpan out) {
  if (out.empty()) return Status::invalid_argument;
  start(reg, true);
  read_burst(reg, Increment::requested, out.data(), out.size());
  finish();
  return Status::ok;
}

Status ChipModel::write_registers(std::uint8_t reg, port::ConstByteSpan data) {
  if (data.empty()) return Status::invalid_argument;
  start(reg, false);
  burst_write(reg, Increment::requested, data.data(), data.size());
  finish();
  return Status::ok;
}

Status ChipModel::do_transact(port::ConstByteSpan header, port::ConstByteSpan tx_payload,
                              port::ByteSpan rx_payload) {
  // Positions count bytes of the one chip-select period: [0, h) the
  // header, [h, total) the payload (see the header's "Wire framing").
  const std::uint8_t a = header[0];
  const bool is_read = (a & wire_.spi_read_bit) != 0;
  const Increment inc = wire_.spi_multi_byte_bit == 0 || (a & wire_.spi_multi_byte_bit) != 0
                            ? Increment::requested
                            : Increment::not_requested;
  auto reg = static_cast<std::uint8_t>(a & ~(wire_.spi_read_bit | wire_.spi_multi_byte_bit));
  const std::size_t h = header.size();
  start(reg, is_read);
  if (is_read) {
    const std::size_t first_data = 1u + wire_.spi_dummy_bytes;
    const std::size_t total = h + tx_payload.size() + rx_payload.size();
    const std::size_t rx_begin = rx_payload.empty() ? total : h;
    // Data the chip shifts out while the caller is not receiving: read
    // (side effects included) and lost.
    for (std::size_t p = first_data; p < rx_begin; ++p) {
      std::uint8_t lost = 0;
      read_burst(reg, inc, &lost, 1);
      reg = next_address(reg, inc);
    }
    std::size_t i = 0;
    for (; i < rx_payload.size() && h + i < first_data; ++i) rx_payload[i] = 0x00;  // dummies
    if (i < rx_payload.size()) read_burst(reg, inc, rx_payload.data() + i, rx_payload.size() - i);
  } else {
    burst_write(reg, inc, header.data() + 1, h - 1);
    burst_write(reg, inc, tx_payload.data(), tx_payload.size());
    for (auto& b : rx_payload) b = 0x00;  // MOSI unknown here: nothing written
  }
  finish();
  return Status::ok;
}

Status ChipModel::do_write_read(std::uint8_t address_7bit, port::ConstByteSpan tx,
                                port::ByteSpan rx) {
  if (address_7bit != wire_.i2c_address) {
    ++transactions_;
    ++nacks_;
    return Status::unavailable;
  }
  const std::uint8_t sub = tx[0];
  const Increment inc =
      wire_.i2c_auto_increment_bit == 0 || (sub & wire_.i2c_auto_increment_bit) != 0
          ? Increment::requested
          : Increment::not_requested;
  auto reg = static_cast<std::uint8_t>(sub & ~wire_.i2c_auto_increment_bit);
  start(reg, !rx.empty());
  if (tx.size() > 1) burst_write(reg, inc, tx.data() + 1, tx.size() - 1);
  if (!rx.empty()) read_burst(reg, inc, rx.data(), rx.size());
  finish();
  return Status::ok;
}

}  // namespace sora::sim::chip
