// SPDX-License-Identifier: MIT
// MPU-6050 / MPU-6000 / MPU-6500 chip model (sora/sim/chip/mpu6xxx_model.hpp)
// against the register maps RM-MPU-6000A-00 / RM-MPU-6500A-00 and the
// product specifications, at the register level and end to end with the
// firmware's own Mpu6xxx driver over SPI and I2C.
//
// Expected values come from the datasheets (reset values, the sample-rate
// rule, the sensitivity table) and from round(rate_dps * sensitivity)
// computed here, never from the model's output.
#include <cmath>
#include <cstdint>
#include <string>

#include <gtest/gtest.h>

#include "chip_test_util.hpp"

#include "sora/port/bus.hpp"
#include "sora/port/drivers/mpu6xxx.hpp"
#include "sora/sim/chip/fault_injector.hpp"
#include "sora/sim/chip/mpu6xxx_model.hpp"

namespace sora::sim::chip {
namespace {

using namespace test;  // chip_test_util.hpp

// Datasheet facts, written out here independently of the model and driver.
constexpr std::uint8_t kWhoAmI = 0x75, kPwrMgmt1 = 0x6B, kSmplrtDiv = 0x19, kConfig = 0x1A,
                       kGyroConfig = 0x1B, kIntPinCfg = 0x37, kIntEnable = 0x38, kIntStatus = 0x3A,
                       kGyroXoutH = 0x43, kSignalPathReset = 0x68, kUserCtrl = 0x6A;
// PS-MPU-6000A §6.1 / PS-MPU-6500A §3.1 sensitivity, LSB/(deg/s), FS_SEL 0..3.
constexpr double kSens[4] = {131.0, 65.5, 32.8, 16.4};
constexpr std::uint64_t kMs = 1000000;

std::int16_t expected_counts(double rate_dps, double lsb_per_dps) {
  // ties away from zero, as the chip rounds here
  return rounded_counts(rate_dps * lsb_per_dps);
}

struct Rig {
  explicit Rig(Mpu6xxxPart part) : chip(clock, rate, part) {}
  VirtualClock clock;
  RecordingRate rate;
  Mpu6xxxModel chip;
};

// ------------------------------------------------------------ registers

TEST(Mpu6xxxModel, ResetValuesFollowTheRegisterMaps) {
  for (const Mpu6xxxPart p : {Mpu6xxxPart::mpu6050, Mpu6xxxPart::mpu6000, Mpu6xxxPart::mpu6500}) {
    Rig r(p);
    const bool is6500 = p == Mpu6xxxPart::mpu6500;
    EXPECT_EQ(rd(r.chip, kWhoAmI), is6500 ? 0x70 : 0x68);
    // RM60 §3: 0x40 (asleep); RM65 §3: 0x01 (awake, CLKSEL 1).
    EXPECT_EQ(rd(r.chip, kPwrMgmt1), is6500 ? 0x01 : 0x40);
    for (const std::uint8_t reg : {kSmplrtDiv, kConfig, kGyroConfig, kIntPinCfg, kIntEnable,
                                   kIntStatus, kSignalPathReset, kUserCtrl}) {
      EXPECT_EQ(rd(r.chip, reg), 0x00) << "register 0x" << std::hex << int{reg};
    }
    std::uint8_t out[6] = {0xAA, 0xAA, 0xAA, 0xAA, 0xAA, 0xAA};
    ASSERT_EQ(r.chip.read_registers(kGyroXoutH, out), Status::ok);
    for (const std::uint8_t b : out) EXPECT_EQ(b, 0x00);
  }
}

TEST(Mpu6xxxModel, WhoAmIAndOutputsAreReadOnly) {
  Rig r(Mpu6xxxPart::mpu6500);
  wr(r.chip, kWhoAmI, 0x12);
  EXPECT_EQ(rd(r.chip, kWhoAmI), 0x70);
  wr(r.chip, kGyroXoutH, 0x12);
  EXPECT_EQ(rd(r.chip, kGyroXoutH), 0x00);
  wr(r.chip, kIntStatus, 0x01);
  EXPECT_EQ(rd(r.chip, kIntStatus), 0x00);
  wr(r.chip, 0x72, 0x01);  // FIFO_COUNTH
  EXPECT_EQ(rd(r.chip, 0x72), 0x00);
}

TEST(Mpu6xxxModel, The6050ComesUpAsleepAndDoesNotSample) {
  Rig r(Mpu6xxxPart::mpu6050);
  wr(r.chip, kIntEnable, 0x01);
  r.clock.advance_ns(50 * kMs);
  EXPECT_EQ(rd(r.chip, kIntStatus), 0x00);
  EXPECT_EQ(r.chip.sensor().samples(), 0u);
  wr(r.chip, kPwrMgmt1, 0x01);  // SLEEP cleared, PLL clock
  r.clock.advance_ns(1 * kMs);  // DLPF_CFG 0: 8 kHz, SMPLRT_DIV 0
  EXPECT_EQ(rd(r.chip, kIntStatus), 0x01);
  EXPECT_EQ(r.chip.sensor().samples(), 8u);
}

TEST(Mpu6xxxModel, DeviceResetSelfClearsAfterTheResetTimeAndRestoresResetValues) {
  Rig r(Mpu6xxxPart::mpu6050);
  wr(r.chip, kPwrMgmt1, 0x01);
  wr(r.chip, kGyroConfig, 0x18);
  wr(r.chip, kPwrMgmt1, 0x80);
  EXPECT_EQ(rd(r.chip, kPwrMgmt1) & 0x80, 0x80) << "DEVICE_RESET reads 1 while the reset runs";
  EXPECT_EQ(rd(r.chip, kGyroConfig), 0x00);
  wr(r.chip, kGyroConfig, 0x08);  // lost: the chip is resetting
  r.clock.advance_ns(Mpu6xxxModel::device_reset_ns - 1);
  EXPECT_EQ(rd(r.chip, kPwrMgmt1) & 0x80, 0x80);
  r.clock.advance_ns(1);
  EXPECT_EQ(rd(r.chip, kPwrMgmt1), 0x40) << "self-cleared; SLEEP set as after power-on";
  EXPECT_EQ(rd(r.chip, kGyroConfig), 0x00);
  EXPECT_EQ(rd(r.chip, kWhoAmI), 0x68);
  r.clock.advance_ns(10 * kMs);
  EXPECT_EQ(r.chip.sensor().samples(), 0u) << "asleep after the reset";
}

TEST(Mpu6xxxModel, The6500ComesOutOfResetAwakeAt8kHz) {
  Rig r(Mpu6xxxPart::mpu6500);
  wr(r.chip, kPwrMgmt1, 0x80);
  r.clock.advance_ns(Mpu6xxxModel::device_reset_ns);
  EXPECT_EQ(rd(r.chip, kPwrMgmt1), 0x01);
  const std::uint64_t before = r.chip.sensor().samples();
  r.clock.advance_ns(kMs);
  rd(r.chip, kIntStatus);
  EXPECT_EQ(r.chip.sensor().samples() - before, 8u) << "DLPF_CFG 0: 8 kHz, no divider";
  expect_accounting(r.chip);
}

TEST(Mpu6xxxModel, SignalPathResetSelfClearsAndKeepsTheSensorRegisters) {
  Rig r(Mpu6xxxPart::mpu6500);
  r.rate.base_dps = {100.0, 0.0, 0.0};
  wr(r.chip, kPwrMgmt1, 0x01);
  r.clock.advance_ns(kMs / 8);
  wr(r.chip, kSignalPathReset, 0x07);
  EXPECT_EQ(rd(r.chip, kSignalPathReset), 0x00);
  std::uint8_t b[2] = {};
  ASSERT_EQ(r.chip.read_registers(kGyroXoutH, b), Status::ok);
  EXPECT_EQ(be(b), expected_counts(100.0, kSens[0]));
  // SIG_COND_RESET (USER_CTRL bit 0) clears them and self-clears.
  r.clock.advance_ns(kMs / 8);
  wr(r.chip, kUserCtrl, 0x01);
  EXPECT_EQ(rd(r.chip, kUserCtrl), 0x00);
  ASSERT_EQ(r.chip.read_registers(kGyroXoutH, b), Status::ok);
  EXPECT_EQ(be(b), 0);
  EXPECT_EQ(r.chip.samples_dropped(), 1u) << "the unread sample the reset cleared";
  expect_accounting(r.chip);
}

struct RateCase {
  Mpu6xxxPart part;
  std::uint8_t dlpf_cfg;
  std::uint8_t smplrt_div;
  std::uint8_t fchoice_b;
  double expected_hz;  // from RM reg 25 / reg 26 (and RM65's FCHOICE rule)
};

TEST(Mpu6xxxModel, SampleRateIsGyroOutputRateOverOnePlusDivider) {
  const RateCase cases[] = {
      {Mpu6xxxPart::mpu6050, 0, 0, 0, 8000.0},
      {Mpu6xxxPart::mpu6050, 7, 7, 0, 1000.0},  // 8 kHz / 8
      {Mpu6xxxPart::mpu6050, 1, 0, 0, 1000.0},
      {Mpu6xxxPart::mpu6050, 3, 4, 0, 200.0},
      {Mpu6xxxPart::mpu6050, 6, 9, 0, 100.0},
      {Mpu6xxxPart::mpu6000, 0, 1, 0, 4000.0},
      {Mpu6xxxPart::mpu6500, 1, 4, 0, 200.0},
      {Mpu6xxxPart::mpu6500, 0, 4, 0, 8000.0},  // divider ignored with DLPF_CFG 0 (RM65 reg 25)
      {Mpu6xxxPart::mpu6500, 7, 9, 0, 8000.0},
      {Mpu6xxxPart::mpu6500, 3, 9, 1, 32000.0},  // FCHOICE_B != 0: 32 kHz, divider ignored
      {Mpu6xxxPart::mpu6500, 3, 9, 2, 32000.0},
  };
  for (const RateCase& c : cases) {
    Rig r(c.part);
    wr(r.chip, kPwrMgmt1, 0x01);
    wr(r.chip, kSmplrtDiv, c.smplrt_div);
    wr(r.chip, kConfig, c.dlpf_cfg);
    wr(r.chip, kGyroConfig, c.fchoice_b);
    const std::uint64_t before = r.chip.sensor().samples();
    r.clock.advance_ns(100 * kMs);
    rd(r.chip, kIntStatus);
    const double got = static_cast<double>(r.chip.sensor().samples() - before) / 0.1;
    EXPECT_DOUBLE_EQ(got, c.expected_hz)
        << "part " << int(c.part) << " dlpf " << int(c.dlpf_cfg) << " div " << int(c.smplrt_div);
  }
}

TEST(Mpu6xxxModel, DataReadyNeedsTheEnableAndClearsOnRead) {
  Rig r(Mpu6xxxPart::mpu6500);
  wr(r.chip, kPwrMgmt1, 0x01);
  wr(r.chip, kConfig, 0x01);  // 1 kHz
  r.clock.advance_ns(kMs);
  EXPECT_EQ(rd(r.chip, kIntStatus), 0x00) << "DATA_RDY_EN clear";
  wr(r.chip, kIntEnable, 0x01);
  r.clock.advance_ns(kMs);
  EXPECT_EQ(rd(r.chip, kIntStatus), 0x01);
  EXPECT_EQ(rd(r.chip, kIntStatus), 0x00) << "cleared by reading INT_STATUS";
  r.clock.advance_ns(kMs);
  rd(r.chip, kGyroXoutH);
  EXPECT_EQ(rd(r.chip, kIntStatus), 0x01) << "INT_RD_CLEAR = 0: other reads leave it";
  wr(r.chip, kIntPinCfg, 0x10);  // INT_RD_CLEAR
  r.clock.advance_ns(kMs);
  rd(r.chip, kGyroXoutH);
  EXPECT_EQ(rd(r.chip, kIntStatus), 0x00) << "INT_RD_CLEAR = 1: any read clears";
}

TEST(Mpu6xxxModel, DataAreBigEndianQuantisedAndSaturated) {
  for (int fs = 0; fs < 4; ++fs) {
    Rig r(Mpu6xxxPart::mpu6050);
    const double full_scale_dps = 250.0 * (1 << fs);
    r.rate.base_dps = {0.4 * full_scale_dps, -0.77 * full_scale_dps, 1.5 * full_scale_dps};
    wr(r.chip, kPwrMgmt1, 0x01);
    wr(r.chip, kGyroConfig, static_cast<std::uint8_t>(fs << 3));
    r.clock.advance_ns(kMs / 8);
    std::uint8_t b[6] = {};
    ASSERT_EQ(r.chip.read_registers(kGyroXoutH, b), Status::ok);
    EXPECT_EQ(be(b), expected_counts(r.rate.base_dps.x, kSens[fs]));
    EXPECT_EQ(be(b + 2), expected_counts(r.rate.base_dps.y, kSens[fs]));
    EXPECT_EQ(be(b + 4), 32767) << "saturated at the upper rail";
    const auto u = static_cast<std::uint16_t>(expected_counts(r.rate.base_dps.x, kSens[fs]));
    EXPECT_EQ(b[0], u >> 8) << "high byte at the lower address";
    r.rate.base_dps = {-3.0 * full_scale_dps, 0.0, 0.0};
    r.clock.advance_ns(kMs / 8);
    ASSERT_EQ(r.chip.read_registers(kGyroXoutH, b), Status::ok);
    EXPECT_EQ(be(b), -32768) << "saturated at the lower rail";
  }
}

TEST(Mpu6xxxModel, ABurstIsOneSampleButSeparateReadsAreNotLocked) {
  Rig r(Mpu6xxxPart::mpu6050);
  r.rate.base_dps = {10.0, 20.0, 30.0};
  r.rate.slope_dps_per_s = {10000.0, 0.0, 0.0};  // +1.25 deg/s per 8 kHz sample
  wr(r.chip, kPwrMgmt1, 0x01);
  wr(r.chip, kGyroConfig, 0x00);
  r.clock.advance_ns(kMs / 8);
  std::uint8_t b[6] = {};
  ASSERT_EQ(r.chip.read_registers(kGyroXoutH, b), Status::ok);
  const std::uint64_t t1 = r.rate.times[r.rate.count - 1];
  EXPECT_EQ(be(b), expected_counts(r.rate.dps_at(t1).x, kSens[0]));
  EXPECT_EQ(be(b + 4), expected_counts(30.0, kSens[0]));
  // The MPU refreshes its user-facing copy whenever the interface is idle:
  // H then L in two transactions around a new sample mix two samples.
  const std::uint8_t h = rd(r.chip, kGyroXoutH);
  r.clock.advance_ns(kMs / 8);
  const std::uint8_t l = rd(r.chip, kGyroXoutH + 1);
  const std::uint64_t t2 = r.rate.times[r.rate.count - 1];
  const auto u1 = static_cast<std::uint16_t>(expected_counts(r.rate.dps_at(t1).x, kSens[0]));
  const auto u2 = static_cast<std::uint16_t>(expected_counts(r.rate.dps_at(t2).x, kSens[0]));
  EXPECT_EQ(h, u1 >> 8);
  EXPECT_EQ(l, u2 & 0xFF);
  EXPECT_NE(u1 & 0xFF, u2 & 0xFF) << "the test's ramp must change the low byte";
}

// ------------------------------------------------------------ wire rules

TEST(Mpu6xxxModel, The6050HasNoSpiSoTheDriverProbeFailsAndNothingLands) {
  Rig r(Mpu6xxxPart::mpu6050);
  port::SpiRegisterBus spi(r.chip, port::spi_read_bit7);
  port::I2cRegisterBus i2c(r.chip, port::I2cAddress::seven_bit<0x68>());
  VirtualDelay delay(r.clock);
  port::Mpu6xxx over_spi(spi, delay, port::Mpu6xxxVariant::mpu6050);
  const port::ProbeResult p = over_spi.probe();
  EXPECT_EQ(p.status, Status::failed_precondition);
  EXPECT_EQ(p.found, 0xFF) << "MISO is not driven";
  ASSERT_EQ(spi.write_u8(kPwrMgmt1, 0x01), Status::ok) << "SPI has no acknowledge";
  std::uint8_t v = 0;
  ASSERT_EQ(i2c.read_u8(kPwrMgmt1, v), Status::ok);
  EXPECT_EQ(v, 0x40) << "the SPI write never reached the registers";
  EXPECT_EQ(r.chip.spi_ignored(), 2u);
  port::Mpu6xxx over_i2c(i2c, delay, port::Mpu6xxxVariant::mpu6050);
  EXPECT_EQ(over_i2c.probe().status, Status::ok);
}

TEST(Mpu6xxxModel, I2cIfDisTurnsI2cOffOnTheSpiPartsOnly) {
  for (const Mpu6xxxPart p : {Mpu6xxxPart::mpu6000, Mpu6xxxPart::mpu6500, Mpu6xxxPart::mpu6050}) {
    Rig r(p);
    port::I2cRegisterBus i2c(r.chip, port::I2cAddress::seven_bit<0x68>());
    port::I2cRegisterBus other(r.chip, port::I2cAddress::seven_bit<0x69>());
    std::uint8_t v = 0;
    EXPECT_EQ(other.read_u8(kWhoAmI, v), Status::unavailable) << "AD0 low: 0x69 is not us";
    ASSERT_EQ(i2c.write_u8(kUserCtrl, 0x10), Status::ok);
    const Status after = i2c.read_u8(kWhoAmI, v);
    if (p == Mpu6xxxPart::mpu6050) {
      EXPECT_EQ(after, Status::ok) << "the 6050 has no SPI to switch to";
    } else {
      EXPECT_EQ(after, Status::unavailable);
      port::SpiRegisterBus spi(r.chip);
      ASSERT_EQ(spi.read_u8(kUserCtrl, v), Status::ok);
      EXPECT_EQ(v, 0x10);
    }
  }
}

TEST(Mpu6xxxModel, AnswersAtTheAd0HighAddress) {
  VirtualClock clock;
  HeldRate rate;
  Mpu6xxxModel chip(clock, rate, Mpu6xxxPart::mpu6050, 0x69);
  port::I2cRegisterBus i2c(chip, port::I2cAddress::seven_bit<0x69>());
  std::uint8_t v = 0;
  ASSERT_EQ(i2c.read_u8(kWhoAmI, v), Status::ok);
  EXPECT_EQ(v, 0x68) << "WHO_AM_I does not reflect AD0 (RM60 reg 117)";
}

// ------------------------------------------------------------ end to end

struct Transport {
  Mpu6xxxPart part;
  port::Mpu6xxxVariant driver_variant;
  bool spi;
};

class Mpu6xxxEndToEnd : public ::testing::TestWithParam<Transport> {};

TEST_P(Mpu6xxxEndToEnd, DriverProbesResetsConfiguresAndReadsTheQuantisedRate) {
  const Transport t = GetParam();
  Rig r(t.part);
  VirtualDelay delay(r.clock);
  port::SpiRegisterBus spi(r.chip, port::spi_read_bit7);
  port::I2cRegisterBus i2c(r.chip, port::I2cAddress::seven_bit<0x68>());
  port::RegisterBus& bus = t.spi ? static_cast<port::RegisterBus&>(spi) : i2c;
  port::Mpu6xxx d(bus, delay, t.driver_variant);
  ASSERT_EQ(d.probe().status, Status::ok);
  ASSERT_EQ(d.reset(), Status::ok);
  EXPECT_GE(delay.total_us() * 1000u, Mpu6xxxModel::device_reset_ns)
      << "the driver waited through the reset on the virtual clock";
  // +-500 deg/s, DLPF_CFG 2 (1 kHz), SMPLRT_DIV 4: 200 Hz.
  ASSERT_EQ(d.configure({port::Mpu6xxxFullScale::dps500, 2, 4}), Status::ok);
  constexpr std::uint64_t kPeriodNs = 5000000;  // 1 kHz / (1 + 4)
  // The z axis ramps through the +500 deg/s rail (32767 / 65.5 = 500.3) at
  // t = 0.2 s; the samples cover about t = 0.11 .. 0.41 s.
  // (Odd constants keep rate * 65.5 off exact .5 ties, where the model's
  // deg -> rad -> deg round trip could round either way.)
  r.rate.base_dps = {12.3456, -45.6789, 440.1234};
  r.rate.slope_dps_per_s = {-50.321, 80.987, 300.4321};
  const std::size_t first = r.rate.count;
  // An awake part (6500) sampled while the driver waited after its reset;
  // from here on nothing may be lost.
  // A sample still held from then is overwritten by the first new one.
  const std::uint64_t dropped_before = r.chip.samples_dropped() + r.chip.samples_held();
  int samples = 0;
  int saturated = 0;
  for (int i = 0; i < 60; ++i) {
    r.clock.advance_ns(kPeriodNs);
    port::GyroSample out[1] = {};
    port::ReadResult res{};
    ASSERT_EQ(d.read_available(port::Span<port::GyroSample>(out), res), Status::ok);
    ASSERT_EQ(res.samples, 1u) << "one new sample per period";
    const std::uint64_t ts = r.rate.times[r.rate.count - 1];
    const Vec3d dps = r.rate.dps_at(ts);
    EXPECT_EQ(out[0].raw.x, expected_counts(dps.x, kSens[1]));
    EXPECT_EQ(out[0].raw.y, expected_counts(dps.y, kSens[1]));
    EXPECT_EQ(out[0].raw.z, expected_counts(dps.z, kSens[1]));
    if (out[0].raw.z == 32767) ++saturated;
    EXPECT_EQ(out[0].dt_ns, kPeriodNs);
    ++samples;
    // Nothing new until the next period: the driver must not read it twice.
    ASSERT_EQ(d.read_available(port::Span<port::GyroSample>(out), res), Status::ok);
    EXPECT_EQ(res.samples, 0u);
  }
  for (std::size_t k = first + 1; k < r.rate.count; ++k) {
    EXPECT_EQ(r.rate.times[k] - r.rate.times[k - 1], kPeriodNs);
  }
  EXPECT_GT(saturated, 0) << "the ramp must reach the rail";
  EXPECT_LT(saturated, samples) << "and start below it";
  EXPECT_EQ(r.chip.samples_read(), static_cast<std::uint64_t>(samples));
  EXPECT_EQ(r.chip.samples_dropped(), dropped_before);
  expect_accounting(r.chip);
}

INSTANTIATE_TEST_SUITE_P(
    Transports, Mpu6xxxEndToEnd,
    ::testing::Values(Transport{Mpu6xxxPart::mpu6050, port::Mpu6xxxVariant::mpu6050, false},
                      Transport{Mpu6xxxPart::mpu6500, port::Mpu6xxxVariant::mpu6500, false},
                      Transport{Mpu6xxxPart::mpu6500, port::Mpu6xxxVariant::mpu6500, true},
                      // An MPU-6000 answers WHO_AM_I 0x68 like a 6050, over SPI too.
                      Transport{Mpu6xxxPart::mpu6000, port::Mpu6xxxVariant::mpu6050, true}),
    [](const ::testing::TestParamInfo<Transport>& param_info) {
      const char* part = param_info.param.part == Mpu6xxxPart::mpu6050   ? "Mpu6050"
                         : param_info.param.part == Mpu6xxxPart::mpu6000 ? "Mpu6000"
                                                                         : "Mpu6500";
      return std::string(part) + (param_info.param.spi ? "Spi" : "I2c");
    });

TEST(Mpu6xxxModel, SlowPollingDropsOverwrittenSamplesAndAccountsForThem) {
  Rig r(Mpu6xxxPart::mpu6500);
  VirtualDelay delay(r.clock);
  port::SpiRegisterBus spi(r.chip);
  port::Mpu6xxx d(spi, delay, port::Mpu6xxxVariant::mpu6500);
  ASSERT_EQ(d.reset(), Status::ok);
  ASSERT_EQ(d.configure({port::Mpu6xxxFullScale::dps2000, 1, 0}), Status::ok);  // 1 kHz
  const std::uint64_t generated_before = r.chip.sensor().samples();
  // (The 6500 is awake after its reset, so samples already came and went
  // during the driver's waits: count from here.)
  const std::uint64_t dropped_before = r.chip.samples_dropped() + r.chip.samples_held();
  r.clock.advance_ns(10 * kMs);  // ten samples, the driver reads the last
  port::GyroSample out[1] = {};
  port::ReadResult res{};
  ASSERT_EQ(d.read_available(port::Span<port::GyroSample>(out), res), Status::ok);
  EXPECT_EQ(res.samples, 1u);
  EXPECT_EQ(r.chip.sensor().samples() - generated_before, 10u);
  EXPECT_EQ(r.chip.samples_dropped() - dropped_before, 9u)
      << "no FIFO: the nine overwritten samples are lost";
  expect_accounting(r.chip);
}

// Probe, reset, every range and ODR, overflow, NACK during configure, corrupt
// bytes and a reset mid-stream: the typed suite, chip_suite_test.cpp.

}  // namespace
}  // namespace sora::sim::chip
