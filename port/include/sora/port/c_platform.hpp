// SPDX-License-Identifier: MIT
// sora::port — C++ adapters over the C platform structs of sora_port.h, so a
// C firmware's transfer/delay functions drive the C++ drivers unchanged.
#pragma once

#include <type_traits>

#include "sora/port/bus.hpp"
#include "sora/port/sora_port.h"

namespace sora::port {

static_assert(std::is_same_v<sora_port_status, int>, "C codes are read as a plain int");
static_assert(SORA_PORT_OK == static_cast<int>(Status::ok));
static_assert(SORA_PORT_INVALID_ARGUMENT == static_cast<int>(Status::invalid_argument));
static_assert(SORA_PORT_UNAVAILABLE == static_cast<int>(Status::unavailable));
static_assert(SORA_PORT_DEADLINE_EXCEEDED == static_cast<int>(Status::deadline_exceeded));
static_assert(SORA_PORT_DATA_LOSS == static_cast<int>(Status::data_loss));

/// A C status code as a sora::Status. The code is taken as the int the C
/// function returned; codes a platform may not return (out_of_range,
/// failed_precondition, anything unknown, negative ones) and a missing
/// function become unavailable, so nothing unknown reads as ok.
constexpr Status from_c_status(sora_port_status code) {
  switch (code) {
    case SORA_PORT_OK:
      return Status::ok;
    case SORA_PORT_INVALID_ARGUMENT:
      return Status::invalid_argument;
    case SORA_PORT_UNAVAILABLE:
      return Status::unavailable;
    case SORA_PORT_DEADLINE_EXCEEDED:
      return Status::deadline_exceeded;
    case SORA_PORT_DATA_LOSS:
      return Status::data_loss;
    default:
      return Status::unavailable;
  }
}

class CSpiDevice final : public SpiDevice {
 public:
  explicit CSpiDevice(const sora_port_spi& spi) : spi_(spi) {}

 private:
  // SpiDevice::transact checked the spans: exactly one payload is not
  // empty, so the other's data() is nullptr (Span keeps no pointer for an
  // empty view) and len is the non-empty one's size.
  Status do_transact(ConstByteSpan header, ConstByteSpan tx, ByteSpan rx) override {
    if (spi_.transact == nullptr) return Status::unavailable;
    return from_c_status(spi_.transact(spi_.context, header.data(), header.size(), tx.data(),
                                       rx.data(), tx.size() + rx.size()));
  }
  sora_port_spi spi_;
};

class CI2cDevice final : public I2cDevice {
 public:
  explicit CI2cDevice(const sora_port_i2c& i2c) : i2c_(i2c) {}

 private:
  Status do_write_read(std::uint8_t address_7bit, ConstByteSpan tx, ByteSpan rx) override {
    if (i2c_.write_read == nullptr) return Status::unavailable;
    return from_c_status(
        i2c_.write_read(i2c_.context, address_7bit, tx.data(), tx.size(), rx.data(), rx.size()));
  }
  sora_port_i2c i2c_;
};

class CDelay final : public Delay {
 public:
  explicit CDelay(const sora_port_delay& delay) : delay_(delay) {}

 private:
  void do_delay_us(std::uint32_t us) override {
    if (delay_.delay_us != nullptr) delay_.delay_us(delay_.context, us);
  }
  sora_port_delay delay_;
};

}  // namespace sora::port
