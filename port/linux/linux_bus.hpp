// SPDX-License-Identifier: MIT
// sora::port Linux adapters (host only, not part of sora::port): a gyro on a
// Raspberry Pi-class board from user space, through spidev and i2c-dev.
#pragma once

#include <cstdint>

#include "sora/port/bus.hpp"

namespace sora::port::linux_host {

/// /dev/spidevB.C: one SPI device (the kernel drives its chip select). A
/// transaction is one SPI_IOC_MESSAGE(2), header then payload, chip select
/// held across both; MOSI is 0x00 during an rx payload.
class Spidev final : public SpiDevice {
 public:
  Spidev() = default;
  ~Spidev();
  Spidev(const Spidev&) = delete;
  Spidev& operator=(const Spidev&) = delete;

  /// Opens the device and sets mode (0..3), 8 bits per word and the clock.
  /// Returns ok, or unavailable (cannot open or configure; see errno).
  [[nodiscard]] Status open(const char* path, std::uint8_t mode, std::uint32_t speed_hz);
  /// errno of the last failed open or transfer (0: none failed yet).
  int last_errno() const { return last_errno_; }

 private:
  Status do_transact(ConstByteSpan header, ConstByteSpan tx, ByteSpan rx) override;
  int fd_ = -1;
  std::uint32_t speed_hz_ = 0;
  int last_errno_ = 0;
};

/// /dev/i2c-N: an I2C controller; each transfer is one I2C_RDWR with a
/// repeated start between the write and the read.
class I2cDev final : public I2cDevice {
 public:
  I2cDev() = default;
  ~I2cDev();
  I2cDev(const I2cDev&) = delete;
  I2cDev& operator=(const I2cDev&) = delete;

  /// Opens the controller. Returns ok, or unavailable (see last_errno()).
  [[nodiscard]] Status open(const char* path);
  /// errno of the last failed open or transfer (0: none failed yet).
  int last_errno() const { return last_errno_; }

 private:
  Status do_write_read(std::uint8_t address_7bit, ConstByteSpan tx, ByteSpan rx) override;
  int fd_ = -1;
  int last_errno_ = 0;
};

/// nanosleep-based delay.
class SleepDelay final : public Delay {
 private:
  void do_delay_us(std::uint32_t microseconds) override;
};

}  // namespace sora::port::linux_host
