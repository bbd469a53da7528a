// SPDX-License-Identifier: MIT
// sora::port Linux adapters: spidev (SPI_IOC_MESSAGE) and i2c-dev (I2C_RDWR).
#include "linux_bus.hpp"

#include <cerrno>
#include <ctime>

#include <fcntl.h>
#include <linux/i2c-dev.h>
#include <linux/i2c.h>
#include <linux/spi/spidev.h>
#include <sys/ioctl.h>
#include <unistd.h>

namespace sora::port::linux_host {
namespace {

// errno of a failed transfer as a sora status: no answer (NACK: ENXIO or
// EREMOTEIO from most I2C controllers), timeout, or another bus error.
Status from_errno(int e) {
  if (e == ETIMEDOUT) return Status::deadline_exceeded;
  if (e == EINVAL) return Status::invalid_argument;
  return Status::unavailable;
}

}  // namespace

Spidev::~Spidev() {
  if (fd_ >= 0) ::close(fd_);
}

Status Spidev::open(const char* path, std::uint8_t mode, std::uint32_t speed_hz) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = ::open(path, O_RDWR | O_CLOEXEC);
  if (fd_ < 0) {
    last_errno_ = errno;
    return Status::unavailable;
  }
  std::uint8_t bits = 8;
  std::uint8_t m = mode;
  if (::ioctl(fd_, SPI_IOC_WR_MODE, &m) < 0 || ::ioctl(fd_, SPI_IOC_WR_BITS_PER_WORD, &bits) < 0 ||
      ::ioctl(fd_, SPI_IOC_WR_MAX_SPEED_HZ, &speed_hz) < 0) {
    last_errno_ = errno;
    ::close(fd_);
    fd_ = -1;
    return Status::unavailable;
  }
  speed_hz_ = speed_hz;
  return Status::ok;
}

// One SPI_IOC_MESSAGE(2): spidev keeps chip select asserted from the first
// transfer of a message to the end of the last one unless a transfer sets
// cs_change (Documentation/spi/spidev), so header and payload share one
// chip-select period. A transfer with no tx_buf shifts out zeroes (spi.h:
// "If the transmit buffer is null, zeroes will be shifted out"), which is
// the rx payload's MOSI; one with no rx_buf discards what comes in.
Status Spidev::do_transact(ConstByteSpan header, ConstByteSpan tx, ByteSpan rx) {
  if (fd_ < 0) return Status::unavailable;
  spi_ioc_transfer t[2]{};
  t[0].tx_buf = reinterpret_cast<std::uintptr_t>(header.data());
  t[0].len = static_cast<std::uint32_t>(header.size());
  t[1].tx_buf = reinterpret_cast<std::uintptr_t>(tx.data());  // 0 when reading
  t[1].rx_buf = reinterpret_cast<std::uintptr_t>(rx.data());  // 0 when writing
  t[1].len = static_cast<std::uint32_t>(tx.size() + rx.size());
  for (spi_ioc_transfer& x : t) {
    x.speed_hz = speed_hz_;
    x.bits_per_word = 8;
  }
  const int n = ::ioctl(fd_, SPI_IOC_MESSAGE(2), t);
  if (n < 0) {
    last_errno_ = errno;
    return from_errno(last_errno_);
  }
  // The ioctl returns the bytes of the whole message.
  return static_cast<std::size_t>(n) == t[0].len + std::size_t{t[1].len} ? Status::ok
                                                                         : Status::data_loss;
}

I2cDev::~I2cDev() {
  if (fd_ >= 0) ::close(fd_);
}

Status I2cDev::open(const char* path) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = ::open(path, O_RDWR | O_CLOEXEC);
  if (fd_ < 0) {
    last_errno_ = errno;
    return Status::unavailable;
  }
  return Status::ok;
}

Status I2cDev::do_write_read(std::uint8_t address_7bit, ConstByteSpan tx, ByteSpan rx) {
  if (fd_ < 0) return Status::unavailable;
  i2c_msg msgs[2] = {};
  msgs[0].addr = address_7bit;
  msgs[0].flags = 0;
  msgs[0].len = static_cast<std::uint16_t>(tx.size());
  msgs[0].buf = const_cast<std::uint8_t*>(tx.data());  // the kernel only reads a write buffer
  msgs[1].addr = address_7bit;
  msgs[1].flags = I2C_M_RD;
  msgs[1].len = static_cast<std::uint16_t>(rx.size());
  msgs[1].buf = rx.data();
  i2c_rdwr_ioctl_data xfer{};
  xfer.msgs = msgs;
  xfer.nmsgs = rx.empty() ? 1u : 2u;
  const int n = ::ioctl(fd_, I2C_RDWR, &xfer);
  if (n < 0) {
    last_errno_ = errno;
    return from_errno(last_errno_);
  }
  return static_cast<unsigned>(n) == xfer.nmsgs ? Status::ok : Status::data_loss;
}

void SleepDelay::do_delay_us(std::uint32_t microseconds) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(microseconds / 1000000u);
  ts.tv_nsec = static_cast<long>((microseconds % 1000000u) * 1000u);
  while (::nanosleep(&ts, &ts) != 0 && errno == EINTR) {
  }
}

}  // namespace sora::port::linux_host
