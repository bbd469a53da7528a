// SPDX-License-Identifier: MIT
// L3GD20H chip model (sora/sim/chip/l3gd20h_model.hpp) against the
// datasheet DocID023469 rev 2, at the register level (raw SPI and I2C
// frames for the MS / SUB auto-increment rules) and end to end with the
// firmware's own L3gd20h driver over SPI and I2C.
//
// Expected values come from the datasheet (reset values, ODR table,
// sensitivity So) and from round(rate_dps * 1000 / So_mdps) computed here.
#include <cmath>
#include <cstdint>
#include <string>

#include <gtest/gtest.h>

#include "chip_test_util.hpp"

#include "sora/integrator.hpp"
#include "sora/port/bus.hpp"
#include "sora/port/drivers/l3gd20h.hpp"
#include "sora/port/pipeline.hpp"
#include "sora/sim/chip/fault_injector.hpp"
#include "sora/sim/chip/l3gd20h_model.hpp"

namespace sora::sim::chip {
namespace {

using namespace test;  // chip_test_util.hpp

constexpr std::uint64_t kMs = 1000000;

// §6 Table 17, written out independently of model and driver.
constexpr std::uint8_t kWhoAmI = 0x0F, kCtrl1 = 0x20, kCtrl2 = 0x21, kCtrl3 = 0x22, kCtrl4 = 0x23,
                       kCtrl5 = 0x24, kStatus = 0x27, kOutXL = 0x28, kFifoCtrl = 0x2E,
                       kFifoSrc = 0x2F, kLowOdr = 0x39;
// Table 3, So in mdps/digit for FS 00, 01, 10.
constexpr double kSoMdps[3] = {8.75, 17.50, 70.0};
constexpr double kFullScaleDps[3] = {245.0, 500.0, 2000.0};

std::int16_t expected_counts(double rate_dps, double so_mdps) {
  return rounded_counts(rate_dps * 1000.0 / so_mdps);
}

struct Rig {
  VirtualClock clock;
  RecordingRate rate;
  L3gd20hModel chip{clock, rate};
};

// CTRL1: DR in [7:6], PD bit 3, all axes on.
constexpr std::uint8_t ctrl1(std::uint8_t dr) {
  return static_cast<std::uint8_t>((dr << 6) | 0x08 | 0x07);
}

// ------------------------------------------------------------ registers

TEST(L3gd20hModel, ResetValuesFollowTheRegisterMap) {
  Rig r;
  EXPECT_EQ(rd(r.chip, kWhoAmI), 0xD7);
  EXPECT_EQ(rd(r.chip, kCtrl1), 0x07) << "power-down, axes enabled";
  for (const std::uint8_t reg : {kCtrl2, kCtrl3, kCtrl4, kCtrl5, kStatus, kFifoCtrl, kLowOdr}) {
    EXPECT_EQ(rd(r.chip, reg), 0x00) << "register 0x" << std::hex << int{reg};
  }
  EXPECT_EQ(rd(r.chip, kFifoSrc), 0x20) << "EMPTY";
  wr(r.chip, kWhoAmI, 0x00);
  EXPECT_EQ(rd(r.chip, kWhoAmI), 0xD7) << "read-only";
  r.clock.advance_ns(100 * kMs);
  EXPECT_EQ(rd(r.chip, kStatus), 0x00);
  EXPECT_EQ(r.chip.sensor().samples(), 0u) << "powered down at reset";
}

TEST(L3gd20hModel, SleepWhenNoAxisIsEnabled) {
  Rig r;
  wr(r.chip, kCtrl1, 0x08);  // PD = 1, Xen = Yen = Zen = 0: sleep
  r.clock.advance_ns(100 * kMs);
  rd(r.chip, kStatus);
  EXPECT_EQ(r.chip.sensor().samples(), 0u);
}

TEST(L3gd20hModel, OdrTableWithAndWithoutLowOdr) {
  const double normal_hz[4] = {100.0, 200.0, 400.0, 800.0};  // Table 21, Low_ODR = 0
  const double low_hz[4] = {12.5, 25.0, 50.0, 50.0};         // Low_ODR = 1
  for (std::uint8_t dr = 0; dr < 4; ++dr) {
    for (const bool low : {false, true}) {
      Rig r;
      wr(r.chip, kLowOdr, low ? 0x01 : 0x00);
      wr(r.chip, kCtrl1, ctrl1(dr));
      r.clock.advance_ns(800 * kMs);
      rd(r.chip, kStatus);
      EXPECT_DOUBLE_EQ(static_cast<double>(r.chip.sensor().samples()) / 0.8,
                       low ? low_hz[dr] : normal_hz[dr])
          << "DR " << int{dr} << " Low_ODR " << low;
    }
  }
}

TEST(L3gd20hModel, SwResResetsTheRegistersAndSelfClears) {
  Rig r;
  wr(r.chip, kCtrl4, 0xA0);
  wr(r.chip, kCtrl1, ctrl1(3));
  wr(r.chip, kLowOdr, 0x04);
  EXPECT_EQ(rd(r.chip, kLowOdr), 0x04) << "SW_RES reads 1 while the chip boots";
  EXPECT_EQ(rd(r.chip, kCtrl4), 0x00);
  EXPECT_EQ(rd(r.chip, kCtrl1), 0x07);
  wr(r.chip, kCtrl4, 0x30);  // lost during the boot
  r.clock.advance_ns(L3gd20hModel::boot_ns);
  EXPECT_EQ(rd(r.chip, kLowOdr), 0x00) << "cleared after the boot";
  EXPECT_EQ(rd(r.chip, kCtrl4), 0x00);
}

TEST(L3gd20hModel, BootSelfClearsAndKeepsTheRegisters) {
  Rig r;
  wr(r.chip, kCtrl4, 0x20);
  wr(r.chip, kCtrl5, 0x80);
  EXPECT_EQ(rd(r.chip, kCtrl5), 0x80);
  r.clock.advance_ns(L3gd20hModel::boot_ns);
  EXPECT_EQ(rd(r.chip, kCtrl5), 0x00);
  EXPECT_EQ(rd(r.chip, kCtrl4), 0x20) << "BOOT reloads trimming, not the user registers";
}

TEST(L3gd20hModel, LowOdrReservedBitsStayZero) {
  Rig r;
  wr(r.chip, kLowOdr, 0xD2);  // bits 7, 6, 4, 1: not writable
  EXPECT_EQ(rd(r.chip, kLowOdr), 0x00);
}

// ------------------------------------------------------------ wire rules

TEST(L3gd20hModel, SpiMsBitDecidesWhetherTheAddressAdvances) {
  Rig r;
  wr(r.chip, kCtrl2, 0x11);
  wr(r.chip, kCtrl3, 0x22);
  wr(r.chip, kCtrl4, 0x33);
  port::SpiDevice& dev = r.chip;
  const std::uint8_t no_ms[1] = {0x80 | kCtrl2};
  std::uint8_t rx[3] = {};
  ASSERT_EQ(dev.transact(no_ms, {}, rx), Status::ok);
  EXPECT_EQ(rx[0], 0x11);
  EXPECT_EQ(rx[1], 0x11) << "MS = 0: the address stays";
  EXPECT_EQ(rx[2], 0x11);
  const std::uint8_t ms[1] = {0x80 | 0x40 | kCtrl2};
  ASSERT_EQ(dev.transact(ms, {}, rx), Status::ok);
  EXPECT_EQ(rx[0], 0x11);
  EXPECT_EQ(rx[1], 0x22);
  EXPECT_EQ(rx[2], 0x33);
  // A write without MS lands every byte on the first register.
  const std::uint8_t w_header[1] = {kCtrl2};
  const std::uint8_t w[2] = {0x5A, 0x6B};
  ASSERT_EQ(dev.transact(w_header, w, {}), Status::ok);
  EXPECT_EQ(rd(r.chip, kCtrl2), 0x6B);
  EXPECT_EQ(rd(r.chip, kCtrl3), 0x22);
}

TEST(L3gd20hModel, I2cSubMsbDecidesWhetherTheAddressAdvances) {
  Rig r;
  wr(r.chip, kCtrl2, 0x11);
  wr(r.chip, kCtrl3, 0x22);
  port::I2cDevice& dev = r.chip;
  std::uint8_t rx[2] = {};
  const std::uint8_t sub[1] = {kCtrl2};
  ASSERT_EQ(dev.write_read(0x6B, sub, rx), Status::ok);
  EXPECT_EQ(rx[1], 0x11) << "SUB MSb clear: the address stays";
  const std::uint8_t sub_ai[1] = {0x80 | kCtrl2};
  ASSERT_EQ(dev.write_read(0x6B, sub_ai, rx), Status::ok);
  EXPECT_EQ(rx[1], 0x22);
  EXPECT_EQ(dev.write_read(0x6A, sub, rx), Status::unavailable) << "SA0 high: 0x6A is not us";
}

TEST(L3gd20hModel, I2cDisTurnsI2cOff) {
  Rig r;
  port::I2cRegisterBus i2c(r.chip, port::I2cAddress::seven_bit<0x6B>(), port::i2c_st_sub_msb);
  ASSERT_EQ(i2c.write_u8(kLowOdr, 0x08), Status::ok);
  std::uint8_t v = 0;
  EXPECT_EQ(i2c.read_u8(kWhoAmI, v), Status::unavailable);
  port::SpiRegisterBus spi(r.chip, port::spi_st_ms_bit6);
  ASSERT_EQ(spi.read_u8(kWhoAmI, v), Status::ok);
  EXPECT_EQ(v, 0xD7) << "SPI still answers";
}

// ------------------------------------------------------------ data

TEST(L3gd20hModel, FullScalesQuantiseAndSaturateLittleEndianOrBigWithBle) {
  for (std::uint8_t fs = 0; fs < 3; ++fs) {
    Rig r;
    const double f = kFullScaleDps[fs];
    r.rate.base_dps = {0.4321 * f, -0.8765 * f, 1.3 * f};
    wr(r.chip, kCtrl4, static_cast<std::uint8_t>(fs << 4));
    wr(r.chip, kCtrl1, ctrl1(3));
    r.clock.advance_ns(1250000);  // one 800 Hz period
    std::uint8_t b[6] = {};
    ASSERT_EQ(r.chip.read_registers(kOutXL, b), Status::ok);
    EXPECT_EQ(le(b), expected_counts(r.rate.base_dps.x, kSoMdps[fs]));
    EXPECT_EQ(le(b + 2), expected_counts(r.rate.base_dps.y, kSoMdps[fs]));
    EXPECT_EQ(le(b + 4), 32767);
    // BLE = 1: the high byte at the lower address.
    wr(r.chip, kCtrl4, static_cast<std::uint8_t>(0x40 | (fs << 4)));
    std::uint8_t big[2] = {};
    ASSERT_EQ(r.chip.read_registers(kOutXL, big), Status::ok);
    EXPECT_EQ(big[0], b[1]);
    EXPECT_EQ(big[1], b[0]);
    wr(r.chip, kCtrl4, static_cast<std::uint8_t>(fs << 4));
    r.rate.base_dps = {-1.3 * f, 0.0, 0.0};
    r.clock.advance_ns(1250000);
    ASSERT_EQ(r.chip.read_registers(kOutXL, b), Status::ok);
    EXPECT_EQ(le(b), -32768);
  }
}

TEST(L3gd20hModel, StatusDataAvailableAndOverrun) {
  Rig r;
  wr(r.chip, kCtrl1, ctrl1(0));  // 100 Hz
  r.clock.advance_ns(10 * kMs);
  EXPECT_EQ(rd(r.chip, kStatus), 0x0F) << "ZYXDA ZDA YDA XDA";
  r.clock.advance_ns(10 * kMs);  // a second sample over the unread first
  EXPECT_EQ(rd(r.chip, kStatus), 0xFF) << "ZYXOR ZOR YOR XOR as well";
  EXPECT_EQ(r.chip.samples_dropped(), 1u);
  std::uint8_t x[2] = {};
  ASSERT_EQ(r.chip.read_registers(kOutXL, x), Status::ok);
  EXPECT_EQ(rd(r.chip, kStatus), 0xEE) << "X read: XDA and XOR clear";
  std::uint8_t yz[4] = {};
  ASSERT_EQ(r.chip.read_registers(kOutXL + 2, yz), Status::ok);
  EXPECT_EQ(rd(r.chip, kStatus), 0x00) << "all read: everything clear";
  expect_accounting(r.chip);
}

TEST(L3gd20hModel, BduKeepsAnAxisCoherentAcrossTransactions) {
  for (const bool bdu : {true, false}) {
    Rig r;
    r.rate.base_dps = {-0.1, 0.0, 0.0};
    r.rate.slope_dps_per_s = {20.0, 0.0, 0.0};  // crosses zero: the high byte flips
    wr(r.chip, kCtrl4, bdu ? 0x80 : 0x00);      // FS 245
    wr(r.chip, kCtrl1, ctrl1(3));               // 800 Hz
    r.clock.advance_ns(3 * 1250000);
    const std::uint8_t low = rd(r.chip, kOutXL);
    const std::uint64_t dropped_before = r.chip.samples_dropped();
    const std::uint64_t t1 = r.rate.last_t_ns;
    r.clock.advance_ns(4 * 1250000);  // four more samples land
    const std::uint8_t high = rd(r.chip, kOutXL + 1);
    const std::uint64_t t2 = r.rate.last_t_ns;
    const auto u1 = static_cast<std::uint16_t>(expected_counts(r.rate.dps_at(t1).x, kSoMdps[0]));
    const auto u2 = static_cast<std::uint16_t>(expected_counts(r.rate.dps_at(t2).x, kSoMdps[0]));
    ASSERT_NE(u1 >> 8, u2 >> 8) << "the ramp must change the high byte";
    EXPECT_EQ(low, u1 & 0xFF);
    EXPECT_EQ(high, (bdu ? u1 : u2) >> 8) << (bdu ? "BDU: one sample" : "no BDU: two samples");
    if (bdu) {
      // The newest waiting sample is presented once the axis is complete.
      std::uint8_t b[2] = {};
      ASSERT_EQ(r.chip.read_registers(kOutXL, b), Status::ok);
      EXPECT_EQ(le(b), static_cast<std::int16_t>(u2));
      EXPECT_EQ(r.chip.samples_dropped() - dropped_before, 3u)
          << "three of the four waiting samples were replaced";
    }
    expect_accounting(r.chip);
  }
}

// ------------------------------------------------------------ end to end

struct Transport {
  bool spi;
  std::uint8_t i2c_address;
};

class L3gd20hEndToEnd : public ::testing::TestWithParam<Transport> {};

TEST_P(L3gd20hEndToEnd, DriverProbesResetsConfiguresAndReadsTheQuantisedRate) {
  const Transport t = GetParam();
  VirtualClock clock;
  RecordingRate rate;
  L3gd20hModel chip(clock, rate, t.i2c_address);
  VirtualDelay delay(clock);
  port::SpiRegisterBus spi(chip, port::spi_st_ms_bit6);
  port::I2cAddress address = port::I2cAddress::seven_bit<port::I2cAddress::first_general>();
  ASSERT_EQ(port::I2cAddress::from_seven_bit(t.i2c_address, address), Status::ok);
  port::I2cRegisterBus i2c(chip, address, port::i2c_st_sub_msb);
  port::RegisterBus& bus = t.spi ? static_cast<port::RegisterBus&>(spi) : i2c;
  port::L3gd20h d(bus, delay);
  ASSERT_EQ(d.probe().status, Status::ok);
  ASSERT_EQ(d.reset(), Status::ok);
  EXPECT_GE(delay.total_us() * 1000u, L3gd20hModel::boot_ns);
  ASSERT_EQ(d.configure({port::L3gd20hFullScale::dps500, port::L3gd20hOdr::hz400, 1}), Status::ok);
  constexpr std::uint64_t kPeriodNs = 2500000;  // 400 Hz
  // z ramps through the +500 rail (32767 * 17.5 mdps = 573.4 deg/s) at
  // t = (573.4 - 550.1234) / 150.321 = 0.155 s; odd constants avoid .5 ties.
  rate.base_dps = {11.1111, -222.2222, 550.1234};
  rate.slope_dps_per_s = {-40.321, 20.987, 150.321};
  const std::uint64_t dropped_before = chip.samples_dropped() + chip.samples_held();
  constexpr int kSamples = 100;
  int saturated = 0;
  std::uint64_t last_t = 0;
  for (int i = 0; i < kSamples; ++i) {
    clock.advance_ns(kPeriodNs);
    port::GyroSample out[1] = {};
    port::ReadResult res{};
    ASSERT_EQ(d.read_available(port::Span<port::GyroSample>(out), res), Status::ok);
    ASSERT_EQ(res.samples, 1u);
    const Vec3d dps = rate.dps_at(rate.last_t_ns);
    EXPECT_EQ(out[0].raw.x, expected_counts(dps.x, kSoMdps[1]));
    EXPECT_EQ(out[0].raw.y, expected_counts(dps.y, kSoMdps[1]));
    EXPECT_EQ(out[0].raw.z, expected_counts(dps.z, kSoMdps[1]));
    if (out[0].raw.z == 32767) ++saturated;
    EXPECT_EQ(out[0].dt_ns, kPeriodNs);
    if (i > 0) {
      EXPECT_EQ(rate.last_t_ns - last_t, kPeriodNs);
    }
    last_t = rate.last_t_ns;
    ASSERT_EQ(d.read_available(port::Span<port::GyroSample>(out), res), Status::ok);
    EXPECT_EQ(res.samples, 0u) << "ZYXDA cleared by the read: no second copy";
  }
  EXPECT_GT(saturated, 0);
  EXPECT_LT(saturated, kSamples);
  EXPECT_EQ(chip.samples_dropped(), dropped_before);
  expect_accounting(chip);
}

INSTANTIATE_TEST_SUITE_P(Transports, L3gd20hEndToEnd,
                         ::testing::Values(Transport{true, 0x6B}, Transport{false, 0x6B},
                                           Transport{false, 0x6A}),
                         [](const ::testing::TestParamInfo<Transport>& param_info) {
                           return std::string(param_info.param.spi ? "Spi" : "I2c") +
                                  (param_info.param.i2c_address == 0x6B ? "Sa0High" : "Sa0Low");
                         });

// ------------------------------------------------------------ pipeline
// Probe, reset, every range and ODR, overflow, NACK during configure, corrupt
// bytes and a reset mid-stream: the typed suite, chip_suite_test.cpp.

TEST(L3gd20hModel, PipelineReportsAChipResetMidStream) {
  // The driver's failed_precondition reaches the caller of GyroPipeline::poll,
  // and nothing more is integrated until the chip is configured again.
  Rig r;
  FaultInjector faults(r.chip);
  VirtualDelay delay(r.clock);
  port::SpiRegisterBus bus(faults, port::spi_st_ms_bit6);
  port::L3gd20h d(bus, delay);
  ASSERT_EQ(d.reset(), Status::ok);
  const port::L3gd20hConfig cfg{port::L3gd20hFullScale::dps500, port::L3gd20hOdr::hz100, 0};
  ASSERT_EQ(d.configure(cfg), Status::ok);
  r.rate.base_dps = {0.0, 0.0, 50.0};
  SoraIntegrator<double> att;
  port::GyroPipeline<port::L3gd20h, SoraIntegrator<double>, 1> pipe(d, att);
  ASSERT_EQ(pipe.start(), Status::ok);
  for (int i = 0; i < 3; ++i) {
    r.clock.advance_ns(10 * kMs);  // 100 Hz
    ASSERT_EQ(pipe.poll(), Status::ok);
  }
  EXPECT_EQ(pipe.counters().integrated, 3u);
  ASSERT_TRUE(faults.reset_chip_before(faults.transactions()));
  r.clock.advance_ns(10 * kMs);
  EXPECT_EQ(pipe.poll(), Status::failed_precondition) << "the chip reset";
  EXPECT_FALSE(d.configured());
  r.clock.advance_ns(10 * kMs);
  EXPECT_EQ(pipe.poll(), Status::failed_precondition) << "until configured again";
  EXPECT_EQ(pipe.counters().integrated, 3u);
  ASSERT_EQ(d.configure(cfg), Status::ok);
  ASSERT_EQ(pipe.start(), Status::ok);
  r.clock.advance_ns(10 * kMs);
  ASSERT_EQ(pipe.poll(), Status::ok);
  EXPECT_EQ(pipe.counters().integrated, 4u);
}

}  // namespace
}  // namespace sora::sim::chip
