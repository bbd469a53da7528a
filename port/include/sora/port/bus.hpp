// SPDX-License-Identifier: MIT
// sora::port — the bus seam.
//
// Two layers, after Pigweed's pw_spi/pw_i2c and its register-device helper:
//
//  * Platform devices (SpiDevice, I2cDevice, Delay): what the firmware
//    implements, one function each: an SPI transaction of a header and one
//    payload under one chip select (pw_spi's Transaction, Zephyr's
//    two-buffer spi_transceive), an I2C write-then-read, a delay. C firmware
//    fills the structs in sora/port/sora_port.h instead (see c_platform.hpp).
//  * RegisterBus: what drivers use, "read N bytes at register R" and "write N
//    bytes at register R". SpiRegisterBus and I2cRegisterBus turn those into
//    wire frames and own each chip family's conventions (SPI read bit, ST's
//    multi-byte bit, I2C address and auto-increment bit); BankedRegisterBus
//    adds register-bank selection on top.
//
// Public methods are non-virtual and check their arguments; the private
// virtual hooks do the work. Every call returns a [[nodiscard]] Status:
//   ok, invalid_argument (bad register/length/address, nothing sent),
//   unavailable (bus error or NACK), deadline_exceeded (bus timeout),
//   data_loss (the transfer was cut short).
// On any non-ok status the contents of an output buffer are unspecified.
#pragma once

#include <cstddef>
#include <cstdint>

#include "sora/port/span.hpp"
#include "sora/status.hpp"

namespace sora::port {

/// Platform: one SPI device (its chip select) on a bus.
class SpiDevice {
 public:
  /// One transaction, chip select asserted before the first header byte and
  /// released after the last payload byte (held across both parts, no gap
  /// that releases it):
  ///  1. header.size() bytes clocked out; the bytes clocked in meanwhile are
  ///     discarded;
  ///  2. either tx_payload.size() bytes clocked out (bytes in discarded), or
  ///     rx_payload.size() bytes clocked in. What goes out on MOSI during an
  ///     rx payload is the platform's choice (its idle level, 0x00 or 0xFF,
  ///     or whatever its receive-only mode sends): no supported chip samples
  ///     MOSI during read data.
  /// Arguments: header.size() >= 1 and exactly one of tx_payload and
  /// rx_payload non-empty, else invalid_argument with nothing clocked. The
  /// spans are the caller's and must not overlap; the platform clocks them
  /// in place (no copy is needed or made).
  /// Returns the platform's status: ok; unavailable (bus error, peripheral
  /// busy); deadline_exceeded (timed out); data_loss (fewer bytes moved
  /// than asked). On non-ok, rx_payload's contents are unspecified.
  [[nodiscard]] Status transact(ConstByteSpan header, ConstByteSpan tx_payload,
                                ByteSpan rx_payload) {
    if (header.empty() || tx_payload.empty() == rx_payload.empty()) {
      return Status::invalid_argument;
    }
    return do_transact(header, tx_payload, rx_payload);
  }

 protected:
  ~SpiDevice() = default;

 private:
  /// Called only with checked arguments (see transact()).
  virtual Status do_transact(ConstByteSpan header, ConstByteSpan tx_payload,
                             ByteSpan rx_payload) = 0;
};

/// Platform: an I2C controller.
class I2cDevice {
 public:
  /// START, address+W, tx, then if rx is not empty repeated START,
  /// address+R, rx; STOP. tx must not be empty. A NACK is unavailable.
  [[nodiscard]] Status write_read(std::uint8_t address_7bit, ConstByteSpan tx, ByteSpan rx) {
    if (tx.empty() || address_7bit > 0x7F) return Status::invalid_argument;
    return do_write_read(address_7bit, tx, rx);
  }

 protected:
  ~I2cDevice() = default;

 private:
  virtual Status do_write_read(std::uint8_t address_7bit, ConstByteSpan tx, ByteSpan rx) = 0;
};

/// Platform: waits at least the given time. Only used by reset/configure.
class Delay {
 public:
  void delay_us(std::uint32_t microseconds) { do_delay_us(microseconds); }

 protected:
  ~Delay() = default;

 private:
  virtual void do_delay_us(std::uint32_t microseconds) = 0;
};

/// How a bus makes a multi-byte register access advance the address.
enum class AutoIncrement : std::uint8_t {
  /// The bus sends the register address unchanged; the chip advances by
  /// itself (InvenSense, Bosch) or by a register bit (LSM6DSO CTRL3_C.IF_INC).
  by_chip,
  /// The bus sets ST's address bit on multi-byte accesses: SPI bit 6 (MS),
  /// I2C the MSb of the sub-address (L3GD20H / I3G4250D, DocID023469 §5).
  st_address_bit,
};

/// What drivers talk to: byte-wide registers with an 8-bit address.
class RegisterBus {
 public:
  /// Largest out.size() / data.size() one read() / write() carries; a
  /// longer one is invalid_argument with nothing sent. Drivers split FIFO
  /// bursts to it.
  std::size_t max_burst() const { return do_max_burst(); }
  /// How this bus frames multi-byte accesses. A driver checks it against
  /// its chip's needs before the first access (a wrong framing reads the
  /// first register N times instead of N registers).
  AutoIncrement auto_increment() const { return do_auto_increment(); }

  /// Reads out.size() >= 1 consecutive registers starting at reg (or
  /// out.size() bytes from one FIFO port register, which does not advance).
  [[nodiscard]] Status read(std::uint8_t reg, ByteSpan out) {
    if (out.empty()) return Status::invalid_argument;
    return do_read(reg, out);
  }
  /// Writes data.size() >= 1 consecutive registers starting at reg.
  [[nodiscard]] Status write(std::uint8_t reg, ConstByteSpan data) {
    if (data.empty()) return Status::invalid_argument;
    return do_write(reg, data);
  }
  [[nodiscard]] Status read_u8(std::uint8_t reg, std::uint8_t& value) {
    std::uint8_t v[1] = {0};
    const Status s = read(reg, v);
    if (s == Status::ok) value = v[0];
    return s;
  }
  [[nodiscard]] Status write_u8(std::uint8_t reg, std::uint8_t value) {
    const std::uint8_t v[1] = {value};
    return write(reg, ConstByteSpan(v));
  }

 protected:
  ~RegisterBus() = default;

 private:
  virtual Status do_read(std::uint8_t reg, ByteSpan out) = 0;
  virtual Status do_write(std::uint8_t reg, ConstByteSpan data) = 0;
  virtual std::size_t do_max_burst() const = 0;
  virtual AutoIncrement do_auto_increment() const = 0;
};

/// How a chip frames its register address on SPI.
struct SpiConventions {
  /// Set in the address byte for a read, clear for a write (every supported
  /// chip: bit 7).
  std::uint8_t read_bit = 0x80;
  /// Set in the address byte of a transfer longer than one byte, where the
  /// chip needs it to auto-increment (ST L3GD20H / I3G4250D: the MS bit,
  /// bit 6, DocID023469 §5.2). 0 when the chip auto-increments by itself
  /// (InvenSense, Bosch) or by a register bit (LSM6DSO IF_INC).
  std::uint8_t multi_byte_bit = 0x00;
};

/// Bit 7 = read, no multi-byte bit: ICM-42688-P, MPU-6500, BMI088 gyro, LSM6DSO.
inline constexpr SpiConventions spi_read_bit7{0x80, 0x00};
/// Bit 7 = read, bit 6 = auto-increment: L3GD20H, I3G4250D.
inline constexpr SpiConventions spi_st_ms_bit6{0x80, 0x40};

/// How a chip frames its register address on I2C.
struct I2cConventions {
  /// Or-ed into the sub-address of a multi-byte transfer to auto-increment
  /// (L3GD20H / I3G4250D: MSb of SUB, DocID023469 §5.1.1). 0 otherwise.
  std::uint8_t auto_increment_bit = 0x00;
};
inline constexpr I2cConventions i2c_plain{0x00};
inline constexpr I2cConventions i2c_st_sub_msb{0x80};

/// Register bus over one SPI device, one transaction per access, no frame
/// buffer: a read is header [reg | read_bit (| multi_byte_bit)] then N bytes
/// clocked straight into the caller's span; a write is header
/// [reg (| multi_byte_bit)] then the caller's N bytes clocked straight out.
/// Register addresses must leave the convention bits free (reg <= 0x7F, or
/// <= 0x3F with a multi-byte bit), else invalid_argument.
class SpiRegisterBus final : public RegisterBus {
 public:
  /// Largest burst (data bytes) of one transaction. Nothing is buffered any
  /// more, so this is not a stack size: it bounds how long one access holds
  /// chip select and keeps the same figure as I2cRegisterBus (whose write
  /// frame is on the stack), so a driver's FIFO split is bus-independent.
  static constexpr std::size_t max_burst_bytes = 64;

  explicit SpiRegisterBus(SpiDevice& device, SpiConventions conventions = spi_read_bit7)
      : device_(device), conv_(conventions) {}

 private:
  Status do_read(std::uint8_t reg, ByteSpan out) override;
  Status do_write(std::uint8_t reg, ConstByteSpan data) override;
  std::size_t do_max_burst() const override { return max_burst_bytes; }
  AutoIncrement do_auto_increment() const override {
    return conv_.multi_byte_bit != 0 ? AutoIncrement::st_address_bit : AutoIncrement::by_chip;
  }
  bool address_ok(std::uint8_t reg) const {
    return (reg & (conv_.read_bit | conv_.multi_byte_bit)) == 0;
  }

  SpiDevice& device_;
  SpiConventions conv_;
};

/// A general-purpose 7-bit I2C address (0x08..0x77; the others are reserved
/// by the I2C specification, UM10204 §3.1.12), checked once when it is made
/// so the transfers need not check it again (after pw_i2c's Address).
class I2cAddress {
 public:
  static constexpr std::uint8_t first_general = 0x08;
  static constexpr std::uint8_t last_general = 0x77;
  static constexpr bool is_general(unsigned address_7bit) {
    return address_7bit >= first_general && address_7bit <= last_general;
  }

  /// A constant address, checked at compile time: I2cAddress::seven_bit<0x68>().
  /// A reserved one does not compile, e.g. seven_bit<0x78>():
  ///   error: static assertion failed: reserved I2C address (general 7-bit
  ///   addresses are 0x08..0x77)
  template <unsigned Address7bit>
  static constexpr I2cAddress seven_bit() {
    static_assert(is_general(Address7bit),
                  "reserved I2C address (general 7-bit addresses are 0x08..0x77)");
    return I2cAddress(static_cast<std::uint8_t>(Address7bit));
  }

  /// An address known only at run time (config, command line): sets `out`
  /// and returns ok for 0x08..0x77; returns invalid_argument and leaves
  /// `out` unchanged for anything else.
  [[nodiscard]] static constexpr Status from_seven_bit(std::uint8_t address_7bit, I2cAddress& out) {
    if (!is_general(address_7bit)) return Status::invalid_argument;
    out = I2cAddress(address_7bit);
    return Status::ok;
  }

  /// The 7-bit value, for I2cDevice::write_read.
  constexpr std::uint8_t seven_bit_value() const { return address_; }
  constexpr bool operator==(I2cAddress other) const { return address_ == other.address_; }
  constexpr bool operator!=(I2cAddress other) const { return address_ != other.address_; }

 private:
  explicit constexpr I2cAddress(std::uint8_t address_7bit) : address_(address_7bit) {}
  std::uint8_t address_;
};

/// Register bus over I2C at one 7-bit address. A read is write_read([reg],
/// out); a write is one write of [reg, data...].
class I2cRegisterBus final : public RegisterBus {
 public:
  /// Largest write burst (data bytes), the same as SpiRegisterBus's so a
  /// driver's FIFO burst split does not depend on the bus.
  static constexpr std::size_t max_write_bytes = 64;

  /// The address is valid by construction (see I2cAddress).
  I2cRegisterBus(I2cDevice& device, I2cAddress address, I2cConventions conventions = i2c_plain)
      : device_(device), address_(address.seven_bit_value()), conv_(conventions) {}

 private:
  Status do_read(std::uint8_t reg, ByteSpan out) override;
  Status do_write(std::uint8_t reg, ConstByteSpan data) override;
  // Writes are limited by the frame on the stack; reads, which need no
  // frame, are held to the same figure so a burst that works on one bus
  // (and on SPI) works on the other (RegisterBus::max_burst's contract).
  std::size_t do_max_burst() const override { return max_write_bytes; }
  AutoIncrement do_auto_increment() const override {
    return conv_.auto_increment_bit != 0 ? AutoIncrement::st_address_bit : AutoIncrement::by_chip;
  }
  bool address_ok(std::uint8_t reg) const { return (reg & conv_.auto_increment_bit) == 0; }

  I2cDevice& device_;
  std::uint8_t address_;
  I2cConventions conv_;
};

/// A register address within a bank.
struct BankedRegister {
  std::uint8_t bank;
  std::uint8_t address;
};

/// Register banks selected by writing a bank-select register that is visible
/// in every bank (ICM-42688-P: REG_BANK_SEL 0x76, DS-000347 §14). Writes the
/// select register only when the bank changes; the first access after
/// construction or invalidate() always writes it, since the chip may have
/// been left in another bank by earlier firmware.
class BankedRegisterBus {
 public:
  BankedRegisterBus(RegisterBus& bus, std::uint8_t bank_select_register)
      : bus_(bus), select_reg_(bank_select_register) {}

  /// Makes `bank` the selected bank (no bus traffic when it already is).
  /// On a failed write the cached bank is forgotten.
  [[nodiscard]] Status select(std::uint8_t bank) {
    if (bank == current_) return Status::ok;
    const Status s = bus_.write_u8(select_reg_, bank);
    current_ = s == Status::ok ? bank : unknown_bank;
    return s;
  }
  [[nodiscard]] Status read(BankedRegister r, ByteSpan out) {
    SORA_TRY(select(r.bank));
    return bus_.read(r.address, out);
  }
  [[nodiscard]] Status write(BankedRegister r, ConstByteSpan data) {
    SORA_TRY(select(r.bank));
    return bus_.write(r.address, data);
  }
  /// The bus underneath, for access within the selected bank.
  RegisterBus& bus() { return bus_; }
  /// Forget the cached bank (the next access writes the select register).
  void invalidate() { current_ = unknown_bank; }
  /// The chip is known to be in `bank` (e.g. after its reset).
  void assume_bank(std::uint8_t bank) { current_ = bank; }

 private:
  static constexpr std::uint8_t unknown_bank = 0xFF;

  RegisterBus& bus_;
  std::uint8_t select_reg_;
  std::uint8_t current_ = unknown_bank;
};

}  // namespace sora::port
