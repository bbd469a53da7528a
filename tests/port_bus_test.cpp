// SPDX-License-Identifier: MIT
// The port seam: span, SPI/I2C framing per chip family, bank selection and
// the C platform structs.
#include <climits>
#include <type_traits>
#include <vector>

#include <gtest/gtest.h>

#include "port_c_platform.h"
#include "port_mocks.hpp"
#include "sora/port/bus.hpp"
#include "sora/port/c_platform.hpp"
#include "sora/port/gyro.hpp"
#include "sora/port/span.hpp"

namespace sora::port {
namespace {

using test::Bytes;
using test::rd;
using test::ScriptedWire;
using test::wr;

// Raw transaction recorder: what the transports put on the wire, one
// entry per chip-select period (one do_transact call is one assertion of
// chip select, held across header and payload).
class RecordingSpi final : public SpiDevice {
 public:
  struct Transaction {
    Bytes header;
    Bytes tx;                     // the tx payload's bytes
    const std::uint8_t* tx_data;  // where the device read them from
    std::uint8_t* rx_data;        // where it clocked the rx payload to
    std::size_t rx_size;
  };
  std::vector<Transaction> log;
  Bytes reply;  // clocked into the rx payload, byte for byte
  Status status = Status::ok;

  Bytes last_header() const { return log.empty() ? Bytes{} : log.back().header; }
  Bytes last_tx() const { return log.empty() ? Bytes{} : log.back().tx; }

 private:
  Status do_transact(ConstByteSpan header, ConstByteSpan tx, ByteSpan rx) override {
    log.push_back({Bytes(header.begin(), header.end()), Bytes(tx.begin(), tx.end()), tx.data(),
                   rx.data(), rx.size()});
    for (std::size_t i = 0; i < rx.size(); ++i) rx[i] = i < reply.size() ? reply[i] : 0xEE;
    return status;
  }
};
class RecordingI2c final : public I2cDevice {
 public:
  std::uint8_t last_address = 0;
  Bytes last_tx;
  std::size_t last_rx = 0;
  Bytes reply;
  Status status = Status::ok;

 private:
  Status do_write_read(std::uint8_t a, ConstByteSpan tx, ByteSpan rx) override {
    last_address = a;
    last_tx.assign(tx.begin(), tx.end());
    last_rx = rx.size();
    for (std::size_t i = 0; i < rx.size(); ++i) rx[i] = i < reply.size() ? reply[i] : 0xEE;
    return status;
  }
};

TEST(PortSpan, ViewsClampsAndConverts) {
  std::uint8_t a[5] = {1, 2, 3, 4, 5};
  ByteSpan s(a);
  EXPECT_EQ(s.size(), 5u);
  EXPECT_EQ(s.subspan(1, 2).size(), 2u);
  EXPECT_EQ(s.subspan(1, 2)[0], 2);
  EXPECT_EQ(s.subspan(3).size(), 2u);
  EXPECT_TRUE(s.subspan(5).empty());
  EXPECT_TRUE(s.subspan(9, 1).empty());
  EXPECT_EQ(s.first(99).size(), 5u);
  ConstByteSpan c = s;
  EXPECT_EQ(c.data(), a);
  EXPECT_TRUE(ByteSpan(nullptr, 3).empty());
}

TEST(PortEndian, BigAndLittleEndianTwosComplement) {
  const std::uint8_t b[2] = {0x80, 0x00};
  EXPECT_EQ(be16(b), -32768);
  EXPECT_EQ(le16(b), 128);
  const std::uint8_t c[2] = {0xFF, 0x7F};
  EXPECT_EQ(be16(c), -129);
  EXPECT_EQ(le16(c), 32767);
  static_assert(to_int16(0xFF, 0xFF) == -1);
  static_assert(Field{5, 3}.mask() == 0xE0 && Field{5, 3}.encode(3) == 0x60);
  static_assert(Field{5, 3}.decode(0x7F) == 3 && !Field{2, 2}.fits(4));
  static_assert(period_ns_from_mhz(32000000) == 31250);
  static_assert(period_ns_from_mhz(833000) == 1200480);  // 1 / 833 Hz, rounded
}

// SPI, InvenSense/Bosch convention: a read is the header [reg | 0x80], then
// the data clocked in (ICM-42688-P DS-000347 §9.3). Regression (issue 17):
// the old seam sent one equal-length full-duplex frame [0xA5, 0, 0, 0] from
// a zeroed stack copy and copied rx[1..] out; now the header goes alone and
// the payload is clocked straight into the caller's span, in the same
// chip-select period.
TEST(PortSpiBus, ReadSendsTheHeaderThenClocksThePayloadIntoTheCallersSpan) {
  RecordingSpi spi;
  spi.reply = {0x11, 0x22, 0x33};
  SpiRegisterBus bus(spi, spi_read_bit7);
  std::uint8_t out[3] = {};
  ASSERT_EQ(bus.read(0x25, out), Status::ok);
  ASSERT_EQ(spi.log.size(), 1u) << "one chip-select period per register access";
  EXPECT_EQ(spi.log[0].header, (Bytes{0xA5}));
  EXPECT_TRUE(spi.log[0].tx.empty()) << "nothing sent after the header";
  EXPECT_EQ(spi.log[0].rx_data, out) << "no receive frame: the payload is the caller's buffer";
  EXPECT_EQ(spi.log[0].rx_size, 3u);
  EXPECT_EQ(Bytes(out, out + 3), (Bytes{0x11, 0x22, 0x33}));
}

// A write is the header [reg] then the caller's bytes, not a copy of them.
TEST(PortSpiBus, WriteSendsTheHeaderThenTheCallersBytesUncopied) {
  RecordingSpi spi;
  SpiRegisterBus bus(spi, spi_read_bit7);
  const std::uint8_t data[3] = {0x0C, 0x1F, 0x77};
  ASSERT_EQ(bus.write(0x4E, ConstByteSpan(data)), Status::ok);
  ASSERT_EQ(spi.log.size(), 1u);
  EXPECT_EQ(spi.log[0].header, (Bytes{0x4E}));
  EXPECT_EQ(spi.log[0].tx, (Bytes{0x0C, 0x1F, 0x77}));
  EXPECT_EQ(spi.log[0].tx_data, data) << "the payload is the caller's span itself";
  EXPECT_EQ(spi.log[0].rx_size, 0u) << "nothing received on a write";
  ASSERT_EQ(bus.write_u8(0x4F, 0x01), Status::ok);
  EXPECT_EQ(spi.log.size(), 2u);
  EXPECT_EQ(spi.last_header(), (Bytes{0x4F}));
  EXPECT_EQ(spi.last_tx(), (Bytes{0x01}));
}

// ST L3GD20H: bit 7 read, bit 6 MS only on multi-byte transfers (§5.2).
TEST(PortSpiBus, StMultiByteBitOnlyOnBursts) {
  RecordingSpi spi;
  SpiRegisterBus bus(spi, spi_st_ms_bit6);
  std::uint8_t six[6] = {};
  ASSERT_EQ(bus.read(0x28, six), Status::ok);
  EXPECT_EQ(spi.last_header(), (Bytes{0xE8}));
  std::uint8_t one = 0;
  ASSERT_EQ(bus.read_u8(0x0F, one), Status::ok);
  EXPECT_EQ(spi.last_header(), (Bytes{0x8F}));
  EXPECT_EQ(spi.log.back().rx_size, 1u);
  const std::uint8_t two[2] = {1, 2};
  ASSERT_EQ(bus.write(0x20, ConstByteSpan(two)), Status::ok);
  EXPECT_EQ(spi.last_header(), (Bytes{0x60}));
  EXPECT_EQ(spi.last_tx(), (Bytes{1, 2}));
}

TEST(PortSpiBus, RejectsAddressesThatCollideWithConventionBitsAndOverlongBursts) {
  RecordingSpi spi;
  SpiRegisterBus bus(spi, spi_st_ms_bit6);
  std::uint8_t v = 0;
  EXPECT_EQ(bus.read_u8(0x40, v), Status::invalid_argument);
  SpiRegisterBus plain(spi, spi_read_bit7);
  EXPECT_EQ(plain.read_u8(0x80, v), Status::invalid_argument);
  std::uint8_t big[SpiRegisterBus::max_burst_bytes + 1] = {};
  EXPECT_EQ(plain.read(0x30, big), Status::invalid_argument);
  EXPECT_EQ(plain.read(0x30, ByteSpan()), Status::invalid_argument);
  EXPECT_TRUE(spi.log.empty()) << "nothing may reach the wire";
}

// The seam's own argument check: a header and exactly one payload, else
// invalid_argument before the platform is called.
TEST(PortSpiDevice, TransactRefusesMalformedCallsWithNothingClocked) {
  RecordingSpi spi;
  SpiDevice& dev = spi;
  const std::uint8_t header[1] = {0x80};
  const std::uint8_t tx[1] = {0};
  std::uint8_t rx[1] = {};
  EXPECT_EQ(dev.transact(ConstByteSpan(), tx, {}), Status::invalid_argument);
  EXPECT_EQ(dev.transact(ConstByteSpan(), {}, rx), Status::invalid_argument);
  EXPECT_EQ(dev.transact(header, {}, {}), Status::invalid_argument);
  EXPECT_EQ(dev.transact(header, tx, rx), Status::invalid_argument);
  EXPECT_TRUE(spi.log.empty());
  EXPECT_EQ(dev.transact(header, {}, rx), Status::ok);
  EXPECT_EQ(dev.transact(header, tx, {}), Status::ok);
  EXPECT_EQ(spi.log.size(), 2u);
}

TEST(PortSpiBus, PassesPlatformErrorsThrough) {
  RecordingSpi spi;
  SpiRegisterBus bus(spi);
  std::uint8_t v = 0x5A;
  for (Status s : {Status::unavailable, Status::deadline_exceeded, Status::data_loss}) {
    spi.status = s;
    EXPECT_EQ(bus.read_u8(0x75, v), s);
    EXPECT_EQ(v, 0x5A) << "output untouched on error";
  }
}

TEST(PortI2cBus, ReadIsWriteOfSubAddressThenRead) {
  RecordingI2c i2c;
  i2c.reply = {0x47};
  I2cRegisterBus bus(i2c, I2cAddress::seven_bit<0x68>());
  std::uint8_t v = 0;
  ASSERT_EQ(bus.read_u8(0x75, v), Status::ok);
  EXPECT_EQ(v, 0x47);
  EXPECT_EQ(i2c.last_address, 0x68);
  EXPECT_EQ(i2c.last_tx, (Bytes{0x75}));
  EXPECT_EQ(i2c.last_rx, 1u);
  const std::uint8_t data[2] = {7, 8};
  ASSERT_EQ(bus.write(0x19, ConstByteSpan(data)), Status::ok);
  EXPECT_EQ(i2c.last_tx, (Bytes{0x19, 7, 8}));
  EXPECT_EQ(i2c.last_rx, 0u);
}

// L3GD20H I2C: the SUB MSb asks for auto-increment (§5.1.1).
TEST(PortI2cBus, StSubAddressMsbOnBursts) {
  RecordingI2c i2c;
  I2cRegisterBus bus(i2c, I2cAddress::seven_bit<0x6B>(), i2c_st_sub_msb);
  std::uint8_t six[6] = {};
  ASSERT_EQ(bus.read(0x28, six), Status::ok);
  EXPECT_EQ(i2c.last_tx, (Bytes{0xA8}));
  std::uint8_t one = 0;
  ASSERT_EQ(bus.read_u8(0x27, one), Status::ok);
  EXPECT_EQ(i2c.last_tx, (Bytes{0x27}));
}

// The bus states its framing and burst limit, so a driver can refuse a bus
// framed for another chip family and split its FIFO bursts to the bus.
TEST(PortBusFraming, BusesReportAutoIncrementAndMaxBurst) {
  RecordingSpi spi;
  RecordingI2c i2c;
  const SpiRegisterBus spi_plain(spi, spi_read_bit7);
  const SpiRegisterBus spi_st(spi, spi_st_ms_bit6);
  const I2cRegisterBus i2c_p(i2c, I2cAddress::seven_bit<0x68>(), i2c_plain);
  const I2cRegisterBus i2c_st(i2c, I2cAddress::seven_bit<0x6B>(), i2c_st_sub_msb);
  EXPECT_EQ(spi_plain.auto_increment(), AutoIncrement::by_chip);
  EXPECT_EQ(spi_st.auto_increment(), AutoIncrement::st_address_bit);
  EXPECT_EQ(i2c_p.auto_increment(), AutoIncrement::by_chip);
  EXPECT_EQ(i2c_st.auto_increment(), AutoIncrement::st_address_bit);
  // 64 data bytes is the documented burst of both transports; one more is
  // refused with nothing sent.
  constexpr std::size_t kDocumentedBurst = 64;
  EXPECT_EQ(spi_plain.max_burst(), kDocumentedBurst);
  EXPECT_EQ(i2c_p.max_burst(), kDocumentedBurst);
  SpiRegisterBus spi_bus(spi, spi_read_bit7);
  I2cRegisterBus i2c_bus(i2c, I2cAddress::seven_bit<0x68>(), i2c_plain);
  std::uint8_t big[kDocumentedBurst + 1] = {};
  EXPECT_EQ(spi_bus.read(0x10, ByteSpan(big, kDocumentedBurst)), Status::ok);
  EXPECT_EQ(i2c_bus.write(0x10, ConstByteSpan(big, kDocumentedBurst)), Status::ok);
  i2c.last_tx.clear();
  EXPECT_EQ(i2c_bus.write(0x10, ConstByteSpan(big, kDocumentedBurst + 1)),
            Status::invalid_argument);
  EXPECT_TRUE(i2c.last_tx.empty());
}

// The address is checked once, when it is made. Constant addresses are
// checked by the compiler: I2cAddress::seven_bit<0x78>() (or <0x07>) does not
// compile ("static assertion failed: reserved I2C address (general 7-bit
// addresses are 0x08..0x77)"); the limits that static_assert uses:
static_assert(I2cAddress::seven_bit<0x08>().seven_bit_value() == 0x08);
static_assert(I2cAddress::seven_bit<0x77>().seven_bit_value() == 0x77);
static_assert(!I2cAddress::is_general(0x07) && !I2cAddress::is_general(0x78));
static_assert(!I2cAddress::is_general(0x00) && !I2cAddress::is_general(0xFF));
static_assert(!I2cAddress::is_general(0x168), "a wide constant is not taken modulo 256");

// Run-time addresses (a config field, a command line) go through the
// factory: reserved ones are invalid_argument and leave the output as it
// was. (Regression, issue 17: I2cRegisterBus took any uint8_t and checked
// it again on every transfer.)
TEST(PortI2cAddress, FactoryRefusesReservedAddressesAndKeepsTheOutput) {
  const I2cAddress before = I2cAddress::seven_bit<0x68>();
  for (const std::uint8_t a :
       {std::uint8_t{0x00}, std::uint8_t{0x07}, std::uint8_t{0x78}, std::uint8_t{0xFF}}) {
    I2cAddress out = before;
    EXPECT_EQ(I2cAddress::from_seven_bit(a, out), Status::invalid_argument) << int(a);
    EXPECT_EQ(out, before);
  }
  for (const std::uint8_t a : {std::uint8_t{0x08}, std::uint8_t{0x6B}, std::uint8_t{0x77}}) {
    I2cAddress out = before;
    EXPECT_EQ(I2cAddress::from_seven_bit(a, out), Status::ok) << int(a);
    EXPECT_EQ(out.seven_bit_value(), a);
  }
}

TEST(PortI2cBus, UsesTheAddressItWasBuiltWithAndPassesNacksThrough) {
  RecordingI2c i2c;
  I2cAddress a = I2cAddress::seven_bit<0x08>();
  ASSERT_EQ(I2cAddress::from_seven_bit(0x69, a), Status::ok);
  I2cRegisterBus bus(i2c, a);
  i2c.status = Status::unavailable;
  EXPECT_EQ(bus.write_u8(0x11, 1), Status::unavailable);
  EXPECT_EQ(i2c.last_address, 0x69);
}

// max_burst() + 1 is refused with nothing sent, on both buses and in both
// directions (RegisterBus::max_burst's contract; the I2C read used to take
// any length, so a driver could work on I2C and fail on SPI).
TEST(PortBusFraming, MaxBurstPlusOneIsRefusedWithNothingSent) {
  RecordingSpi spi;
  RecordingI2c i2c;
  SpiRegisterBus sbus(spi);
  I2cRegisterBus ibus(i2c, I2cAddress::seven_bit<0x68>());
  std::uint8_t big[SpiRegisterBus::max_burst_bytes + 1] = {};
  RegisterBus* buses[2] = {&sbus, &ibus};
  for (RegisterBus* bus : buses) {
    const std::size_t m = bus->max_burst();
    ASSERT_LT(m, sizeof big);
    EXPECT_EQ(bus->read(0x10, ByteSpan(big, m + 1)), Status::invalid_argument);
    EXPECT_EQ(bus->write(0x10, ConstByteSpan(big, m + 1)), Status::invalid_argument);
  }
  EXPECT_TRUE(spi.log.empty());
  EXPECT_TRUE(i2c.last_tx.empty());
  for (RegisterBus* bus : buses) {
    EXPECT_EQ(bus->read(0x10, ByteSpan(big, bus->max_burst())), Status::ok);
    EXPECT_EQ(bus->write(0x10, ConstByteSpan(big, bus->max_burst())), Status::ok);
  }
  ASSERT_EQ(spi.log.size(), 2u);
  EXPECT_EQ(spi.log[0].rx_size, SpiRegisterBus::max_burst_bytes);
  EXPECT_EQ(spi.log[1].tx.size(), SpiRegisterBus::max_burst_bytes);
}

TEST(PortBankedBus, WritesBankSelectOnlyOnChangeAndAfterInvalidate) {
  const test::WireRule rule{0x80, 0, 0x68, 0};
  ScriptedWire wire(rule, {wr(0x76, {0x00}), rd(0x75, {0x47}), rd(0x75, {0x47}), wr(0x76, {0x01}),
                           rd(0x7A, {0x00}), wr(0x76, {0x00}), rd(0x75, {0x47})});
  SpiRegisterBus spi(wire);
  BankedRegisterBus banks(spi, 0x76);
  std::uint8_t v[1] = {};
  ASSERT_EQ(banks.read({0, 0x75}, v), Status::ok);
  ASSERT_EQ(banks.read({0, 0x75}, v), Status::ok);
  ASSERT_EQ(banks.read({1, 0x7A}, v), Status::ok);
  banks.invalidate();
  ASSERT_EQ(banks.read({0, 0x75}, v), Status::ok);
  EXPECT_TRUE(wire.all_consumed());
}

TEST(PortBankedBus, FailedSelectIsRetried) {
  const test::WireRule rule{0x80, 0, 0x68, 0};
  ScriptedWire wire(rule,
                    {wr(0x76, {0x00}, Status::unavailable), wr(0x76, {0x00}), rd(0x75, {0x47})});
  SpiRegisterBus spi(wire);
  BankedRegisterBus banks(spi, 0x76);
  std::uint8_t v[1] = {};
  EXPECT_EQ(banks.read({0, 0x75}, v), Status::unavailable);
  EXPECT_EQ(banks.read({0, 0x75}, v), Status::ok);
  EXPECT_TRUE(wire.all_consumed());
}

TEST(PortCPlatform, CStructsDriveTheTransports) {
  c_loopback lb{};
  CSpiDevice spi(c_loopback_spi(&lb));
  SpiRegisterBus sbus(spi);
  std::uint8_t out[2] = {};
  ASSERT_EQ(sbus.read(0x22, out), Status::ok);
  // The C function gets the header, then the caller's own buffer as rx.
  EXPECT_EQ(lb.last_header_len, 1u);
  EXPECT_EQ(lb.last_header0, 0xA2);
  EXPECT_EQ(lb.last_tx, nullptr);
  EXPECT_EQ(lb.last_rx, out);
  EXPECT_EQ(lb.last_len, 2u);
  EXPECT_EQ(out[0], 0x5D);  // the loopback answers ~header + i: ~0xA2 = 0x5D
  EXPECT_EQ(out[1], 0x5E);
  const std::uint8_t data[3] = {1, 2, 3};
  ASSERT_EQ(sbus.write(0x23, ConstByteSpan(data)), Status::ok);
  EXPECT_EQ(lb.last_header0, 0x23);
  EXPECT_EQ(lb.last_tx, data);
  EXPECT_EQ(lb.last_rx, nullptr);
  EXPECT_EQ(lb.last_len, 3u);
  CI2cDevice i2c(c_loopback_i2c(&lb));
  I2cRegisterBus ibus(i2c, I2cAddress::seven_bit<0x6A>());
  ASSERT_EQ(ibus.read(0x22, out), Status::ok);
  EXPECT_EQ(lb.last_address, 0x6A);
  EXPECT_EQ(out[1], 0x23);
  lb.fail = 1;
  EXPECT_EQ(ibus.read(0x22, out), Status::unavailable);
  EXPECT_EQ(sbus.read(0x22, out), Status::unavailable);
  CDelay d(c_loopback_delay(&lb));
  d.delay_us(250);
  EXPECT_EQ(lb.delay_us_total, 250u);
  EXPECT_EQ(from_c_status(6), Status::unavailable);
  sora_port_spi none{nullptr, nullptr};
  CSpiDevice missing(none);
  SpiRegisterBus mbus(missing);
  EXPECT_EQ(mbus.read(0x22, out), Status::unavailable);
}

// Regression (issue 12 §4): a C HAL returning a code outside the enum's
// values used to reach C++ as an out-of-range enum (undefined behaviour,
// reported by the sanitized twin's -fsanitize=enum). Every unknown int must
// read as unavailable, on both transports, and leave the output untouched.
// The C type itself must be an integer: with the enum type, an unknown code
// was already undefined behaviour on the C++ side before any mapping (GCC's
// UBSan does not see that load; Clang's -fsanitize=enum does).
static_assert(std::is_integral_v<sora_port_status>, "C status codes are read as a plain int");

TEST(PortCPlatform, UnknownCStatusCodesAreUnavailable) {
  const int codes[] = {2, 6, 7, 8, 255, 256, -1, INT_MAX, INT_MIN};
  for (const int code : codes) {
    c_loopback lb{};
    lb.use_code = 1;
    lb.code = code;
    CSpiDevice spi(c_loopback_spi(&lb));
    SpiRegisterBus sbus(spi);
    CI2cDevice i2c(c_loopback_i2c(&lb));
    I2cRegisterBus ibus(i2c, I2cAddress::seven_bit<0x6A>());
    std::uint8_t out[2] = {0x5A, 0xA5};
    EXPECT_EQ(sbus.read(0x22, out), Status::unavailable) << code;
    EXPECT_EQ(ibus.read(0x22, out), Status::unavailable) << code;
    EXPECT_EQ(ibus.write_u8(0x22, 1), Status::unavailable) << code;
    EXPECT_EQ(out[0], 0x5A);
    EXPECT_EQ(out[1], 0xA5);
    EXPECT_EQ(lb.calls, 3);
  }
  // The known codes map one to one.
  EXPECT_EQ(from_c_status(SORA_PORT_OK), Status::ok);
  EXPECT_EQ(from_c_status(SORA_PORT_INVALID_ARGUMENT), Status::invalid_argument);
  EXPECT_EQ(from_c_status(SORA_PORT_UNAVAILABLE), Status::unavailable);
  EXPECT_EQ(from_c_status(SORA_PORT_DEADLINE_EXCEEDED), Status::deadline_exceeded);
  EXPECT_EQ(from_c_status(SORA_PORT_DATA_LOSS), Status::data_loss);
}

}  // namespace
}  // namespace sora::port
