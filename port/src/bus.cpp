// SPDX-License-Identifier: MIT
// sora::port — SPI and I2C register transports.
//
// SPI needs no frame: the header is one byte on the stack and the payload is
// the caller's span, handed to the device as it is (SpiDevice::transact).
// The I2C write still builds [sub-address, data...] in one frame, since
// I2cDevice::write_read takes the whole write as one span; only the bytes it
// sends are written. Its byte loop is kept a loop (see copy_bytes), so the
// port itself needs neither memcpy nor memset from a bare image.
#include "sora/port/bus.hpp"

namespace sora::port {
namespace {

// An empty asm statement that "modifies" the index makes the loop opaque to
// GCC's and Clang's loop-idiom recognition, which would otherwise replace it
// by a memcpy call (a -nostdlib image must then provide it). It emits no
// instruction; bursts are at most 64 bytes.
void copy_bytes(std::uint8_t* dst, const std::uint8_t* src, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    dst[i] = src[i];
    __asm__("" : "+r"(i));
  }
}

}  // namespace

Status SpiRegisterBus::do_read(std::uint8_t reg, ByteSpan out) {
  if (!address_ok(reg) || out.size() > max_burst_bytes) return Status::invalid_argument;
  const std::uint8_t multi = out.size() > 1 ? conv_.multi_byte_bit : std::uint8_t{0};
  const std::uint8_t header[1] = {static_cast<std::uint8_t>(reg | conv_.read_bit | multi)};
  return device_.transact(ConstByteSpan(header), ConstByteSpan(), out);
}

Status SpiRegisterBus::do_write(std::uint8_t reg, ConstByteSpan data) {
  if (!address_ok(reg) || data.size() > max_burst_bytes) return Status::invalid_argument;
  const std::uint8_t multi = data.size() > 1 ? conv_.multi_byte_bit : std::uint8_t{0};
  const std::uint8_t header[1] = {static_cast<std::uint8_t>(reg | multi)};
  return device_.transact(ConstByteSpan(header), data, ByteSpan());
}

Status I2cRegisterBus::do_read(std::uint8_t reg, ByteSpan out) {
  if (!address_ok(reg) || out.size() > max_write_bytes) return Status::invalid_argument;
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
