// SPDX-License-Identifier: MIT
// sora::port — SPI and I2C register transports.
#include "sora/port/bus.hpp"

namespace sora::port {

Status SpiRegisterBus::do_read(std::uint8_t reg, ByteSpan out) {
  if (!address_ok(reg) || out.size() > max_burst_bytes) return Status::invalid_argument;
  std::uint8_t tx[1 + max_burst_bytes] = {};
  std::uint8_t rx[1 + max_burst_bytes] = {};
  const std::size_t n = 1 + out.size();
  const std::uint8_t multi = out.size() > 1 ? conv_.multi_byte_bit : std::uint8_t{0};
  tx[0] = static_cast<std::uint8_t>(reg | conv_.read_bit | multi);
  const Status s = device_.transfer(ConstByteSpan(tx, n), ByteSpan(rx, n));
  if (s != Status::ok) return s;
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = rx[1 + i];
  return Status::ok;
}

Status SpiRegisterBus::do_write(std::uint8_t reg, ConstByteSpan data) {
  if (!address_ok(reg) || data.size() > max_burst_bytes) return Status::invalid_argument;
  std::uint8_t tx[1 + max_burst_bytes] = {};
  std::uint8_t rx[1 + max_burst_bytes] = {};
  const std::size_t n = 1 + data.size();
  const std::uint8_t multi = data.size() > 1 ? conv_.multi_byte_bit : std::uint8_t{0};
  tx[0] = static_cast<std::uint8_t>(reg | multi);
  for (std::size_t i = 0; i < data.size(); ++i) tx[1 + i] = data[i];
  return device_.transfer(ConstByteSpan(tx, n), ByteSpan(rx, n));
}

Status I2cRegisterBus::do_read(std::uint8_t reg, ByteSpan out) {
  if (!address_ok(reg)) return Status::invalid_argument;
  const std::uint8_t ai = out.size() > 1 ? conv_.auto_increment_bit : std::uint8_t{0};
  const std::uint8_t sub[1] = {static_cast<std::uint8_t>(reg | ai)};
  return device_.write_read(address_, ConstByteSpan(sub), out);
}

Status I2cRegisterBus::do_write(std::uint8_t reg, ConstByteSpan data) {
  if (!address_ok(reg) || data.size() > max_write_bytes) return Status::invalid_argument;
  std::uint8_t frame[1 + max_write_bytes] = {};
  const std::uint8_t ai = data.size() > 1 ? conv_.auto_increment_bit : std::uint8_t{0};
  frame[0] = static_cast<std::uint8_t>(reg | ai);
  for (std::size_t i = 0; i < data.size(); ++i) frame[1 + i] = data[i];
  return device_.write_read(address_, ConstByteSpan(frame, 1 + data.size()), ByteSpan());
}

}  // namespace sora::port
