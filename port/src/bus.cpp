// SPDX-License-Identifier: MIT
// sora::port — SPI and I2C register transports.
//
// The frames live on the stack, sized for the largest burst, and only the
// bytes a transfer sends are written: the receive frame is filled by the
// device, the transmit frame's dummy bytes are zeroed up to the burst's
// length (not all 65). The byte loops are kept as loops (see copy_bytes), so
// the port itself needs neither memcpy nor memset from a bare image.
#include "sora/port/bus.hpp"

namespace sora::port {
namespace {

// An empty asm statement that "modifies" the index makes each loop opaque to
// GCC's and Clang's loop-idiom recognition, which would otherwise replace it
// by a memcpy/memset call (a -nostdlib image must then provide those). It
// emits no instruction; bursts are at most 64 bytes.
void copy_bytes(std::uint8_t* dst, const std::uint8_t* src, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    dst[i] = src[i];
    __asm__("" : "+r"(i));
  }
}
void zero_bytes(std::uint8_t* dst, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    dst[i] = 0;
    __asm__("" : "+r"(i));
  }
}

}  // namespace

Status SpiRegisterBus::do_read(std::uint8_t reg, ByteSpan out) {
  if (!address_ok(reg) || out.size() > max_burst_bytes) return Status::invalid_argument;
  std::uint8_t tx[1 + max_burst_bytes];  // written below up to n
  std::uint8_t rx[1 + max_burst_bytes];  // written by the device
  const std::size_t n = 1 + out.size();
  const std::uint8_t multi = out.size() > 1 ? conv_.multi_byte_bit : std::uint8_t{0};
  tx[0] = static_cast<std::uint8_t>(reg | conv_.read_bit | multi);
  zero_bytes(tx + 1, out.size());  // dummy bytes clocked out while reading
  const Status s = device_.transfer(ConstByteSpan(tx, n), ByteSpan(rx, n));
  if (s != Status::ok) return s;
  copy_bytes(out.data(), rx + 1, out.size());
  return Status::ok;
}

Status SpiRegisterBus::do_write(std::uint8_t reg, ConstByteSpan data) {
  if (!address_ok(reg) || data.size() > max_burst_bytes) return Status::invalid_argument;
  std::uint8_t tx[1 + max_burst_bytes];  // written below up to n
  std::uint8_t rx[1 + max_burst_bytes];  // written by the device, not read
  const std::size_t n = 1 + data.size();
  const std::uint8_t multi = data.size() > 1 ? conv_.multi_byte_bit : std::uint8_t{0};
  tx[0] = static_cast<std::uint8_t>(reg | multi);
  copy_bytes(tx + 1, data.data(), data.size());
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
  std::uint8_t frame[1 + max_write_bytes];  // written below up to 1 + data.size()
  const std::uint8_t ai = data.size() > 1 ? conv_.auto_increment_bit : std::uint8_t{0};
  frame[0] = static_cast<std::uint8_t>(reg | ai);
  copy_bytes(frame + 1, data.data(), data.size());
  return device_.write_read(address_, ConstByteSpan(frame, 1 + data.size()), ByteSpan());
}

}  // namespace sora::port
