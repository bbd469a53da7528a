// SPDX-License-Identifier: MIT
// Test doubles for the port layer: scripted bus mocks (an expected list of
// register transactions, checked at the wire for SPI or I2C, then checked
// all consumed) and a register-file fake with hooks for behaviour tests.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sora/port/bus.hpp"

namespace sora::port::test {

using Bytes = std::vector<std::uint8_t>;

/// How a chip frames addresses on the wire, written from each datasheet
/// (independently of the transports' own constants).
struct WireRule {
  std::uint8_t spi_read_bit;   // SPI: set for a read
  std::uint8_t spi_multi_bit;  // SPI: set on a multi-byte transfer (0: none)
  std::uint8_t i2c_address;    // 7-bit
  std::uint8_t i2c_multi_bit;  // I2C sub-address bit for auto-increment (0: none)
};

enum class Transport { spi, i2c };
inline std::string transport_name(const ::testing::TestParamInfo<Transport>& info) {
  return info.param == Transport::spi ? "Spi" : "I2c";
}

/// One expected register transaction and what the "chip" answers.
struct Txn {
  bool is_read;
  std::uint8_t reg;
  Bytes data;  // read: bytes returned; write: bytes expected
  Status status = Status::ok;
};
inline Txn rd(std::uint8_t reg, Bytes data, Status s = Status::ok) {
  return {true, reg, std::move(data), s};
}
inline Txn wr(std::uint8_t reg, Bytes data, Status s = Status::ok) {
  return {false, reg, std::move(data), s};
}

inline std::string hex(unsigned v) {
  const char* d = "0123456789ABCDEF";
  return std::string("0x") + d[(v >> 4) & 0xF] + d[v & 0xF];
}

/// Scripted mock at the wire: one platform device that answers both as an
/// SPI device and an I2C controller, decoding frames by the WireRule.
class ScriptedWire final : public SpiDevice, public I2cDevice {
 public:
  ScriptedWire(WireRule rule, std::vector<Txn> script)
      : rule_(rule), script_(script.begin(), script.end()) {}

  bool all_consumed() const { return script_.empty(); }
  std::size_t remaining() const { return script_.size(); }
  int transactions() const { return count_; }

 private:
  // SpiRegisterBus's frame: a one-byte address header, then the data as the
  // payload (rx for a read, tx for a write).
  Status do_transact(ConstByteSpan header, ConstByteSpan tx, ByteSpan rx) override {
    ++count_;
    EXPECT_EQ(header.size(), 1u) << "SPI header is the address byte alone";
    const std::uint8_t a = header[0];
    const bool is_read = (a & rule_.spi_read_bit) != 0;
    EXPECT_EQ(is_read, !rx.empty()) << "a read clocks data in, a write out, at " << hex(a);
    const std::size_t n = tx.size() + rx.size();
    std::uint8_t reg = static_cast<std::uint8_t>(a & ~rule_.spi_read_bit);
    if (rule_.spi_multi_bit != 0) {
      const bool multi = (a & rule_.spi_multi_bit) != 0;
      EXPECT_EQ(multi, n > 1) << "SPI multi-byte bit wrong in address byte " << hex(a);
      reg = static_cast<std::uint8_t>(reg & ~rule_.spi_multi_bit);
    }
    Txn t;
    if (!next(t, is_read, reg, n)) return Status::unavailable;
    if (is_read) {
      for (std::size_t i = 0; i < rx.size() && i < t.data.size(); ++i) rx[i] = t.data[i];
    } else {
      EXPECT_EQ(Bytes(tx.begin(), tx.end()), t.data) << "SPI write data at " << hex(reg);
    }
    return t.status;
  }

  Status do_write_read(std::uint8_t address, ConstByteSpan tx, ByteSpan rx) override {
    ++count_;
    EXPECT_EQ(address, rule_.i2c_address) << "I2C address";
    const bool is_read = !rx.empty();
    const std::size_t n = is_read ? rx.size() : tx.size() - 1;
    std::uint8_t reg = tx[0];
    if (rule_.i2c_multi_bit != 0) {
      EXPECT_EQ((reg & rule_.i2c_multi_bit) != 0, n > 1)
          << "I2C auto-increment bit in " << hex(reg);
      reg = static_cast<std::uint8_t>(reg & ~rule_.i2c_multi_bit);
    }
    if (is_read) {
      EXPECT_EQ(tx.size(), 1u) << "I2C read sends only the sub-address";
    }
    Txn t;
    if (!next(t, is_read, reg, n)) return Status::unavailable;
    if (is_read) {
      for (std::size_t i = 0; i < n && i < t.data.size(); ++i) rx[i] = t.data[i];
    } else {
      EXPECT_EQ(Bytes(tx.begin() + 1, tx.end()), t.data) << "I2C write data at " << hex(reg);
    }
    return t.status;
  }

  bool next(Txn& t, bool is_read, std::uint8_t reg, std::size_t n) {
    if (script_.empty()) {
      ADD_FAILURE() << "unexpected " << (is_read ? "read" : "write") << " of " << n << " at "
                    << hex(reg);
      return false;
    }
    t = script_.front();
    script_.pop_front();
    EXPECT_EQ(t.is_read, is_read) << "transaction kind at " << hex(reg);
    EXPECT_EQ(t.reg, reg) << "register (expected " << hex(t.reg) << ", got " << hex(reg) << ")";
    EXPECT_EQ(t.data.size(), n) << "length at " << hex(reg);
    return true;
  }

  WireRule rule_;
  std::deque<Txn> script_;
  int count_ = 0;
};

/// Register-file fake: 256 byte registers, auto-incrementing bursts (except
/// registers marked as FIFO ports), hooks for side effects, and NACK
/// injection on a chosen transaction index.
class FakeChip final : public SpiDevice, public I2cDevice {
 public:
  explicit FakeChip(WireRule rule) : rule_(rule) {}

  std::uint8_t regs[256] = {};
  /// Called after a register is written.
  std::function<void(std::uint8_t reg, std::uint8_t value)> on_write;
  /// Called to read a register; default returns regs[reg].
  std::function<std::uint8_t(std::uint8_t reg)> on_read;
  /// Registers that do not advance in a burst (FIFO ports).
  std::vector<std::uint8_t> fifo_ports;
  /// Transaction index (0-based) that NACKs, or -1.
  int nack_at = -1;
  /// Status returned by every transaction from nack_at on (not just one).
  bool nack_forever = false;
  int transactions = 0;

 private:
  Status do_transact(ConstByteSpan header, ConstByteSpan tx, ByteSpan rx) override {
    const std::uint8_t a = header[0];
    const bool is_read = (a & rule_.spi_read_bit) != 0;
    const auto reg = static_cast<std::uint8_t>(a & ~(rule_.spi_read_bit | rule_.spi_multi_bit));
    if (fail()) return Status::unavailable;
    EXPECT_EQ(header.size(), 1u) << "SPI header is the address byte alone";
    if (is_read) {
      read_burst(reg, rx);
    } else {
      write_burst(reg, tx);
    }
    return Status::ok;
  }
  Status do_write_read(std::uint8_t address, ConstByteSpan tx, ByteSpan rx) override {
    if (address != rule_.i2c_address) return Status::unavailable;  // nobody answers
    const auto reg = static_cast<std::uint8_t>(tx[0] & ~rule_.i2c_multi_bit);
    if (fail()) return Status::unavailable;
    if (!rx.empty()) {
      read_burst(reg, rx);
    } else {
      write_burst(reg, tx.subspan(1));
    }
    return Status::ok;
  }
  bool fail() {
    const int i = transactions++;
    return nack_at >= 0 && (i == nack_at || (nack_forever && i > nack_at));
  }
  bool is_port(std::uint8_t reg) const {
    for (std::uint8_t p : fifo_ports) {
      if (p == reg) return true;
    }
    return false;
  }
  void read_burst(std::uint8_t reg, ByteSpan out) {
    for (std::size_t i = 0; i < out.size(); ++i) {
      out[i] = on_read ? on_read(reg) : regs[reg];
      if (!is_port(reg)) reg = static_cast<std::uint8_t>(reg + 1);
    }
  }
  void write_burst(std::uint8_t reg, ConstByteSpan data) {
    for (std::size_t i = 0; i < data.size(); ++i) {
      regs[reg] = data[i];
      if (on_write) on_write(reg, data[i]);
      if (!is_port(reg)) reg = static_cast<std::uint8_t>(reg + 1);
    }
  }

  WireRule rule_;
};

/// Delay that only adds up what it was asked for.
class RecordingDelay final : public Delay {
 public:
  std::uint64_t total_us = 0;
  int calls = 0;

 private:
  void do_delay_us(std::uint32_t us) override {
    total_us += us;
    ++calls;
  }
};

/// A test's I2C address as an I2cAddress; a reserved one fails the test.
inline I2cAddress checked_i2c_address(std::uint8_t address_7bit) {
  I2cAddress out = I2cAddress::seven_bit<I2cAddress::first_general>();
  EXPECT_EQ(I2cAddress::from_seven_bit(address_7bit, out), Status::ok)
      << "reserved I2C address " << hex(address_7bit) << " in a test";
  return out;
}

/// The RegisterBus a driver test runs on, for either transport.
class BusFor {
 public:
  template <typename Device>
  BusFor(Transport t, Device& dev, SpiConventions spi, std::uint8_t i2c_address, I2cConventions i2c)
      : spi_(dev, spi), i2c_(dev, checked_i2c_address(i2c_address), i2c), t_(t) {}
  RegisterBus& bus() { return t_ == Transport::spi ? static_cast<RegisterBus&>(spi_) : i2c_; }

 private:
  SpiRegisterBus spi_;
  I2cRegisterBus i2c_;
  Transport t_;
};

}  // namespace sora::port::test
