// SPDX-License-Identifier: MIT
// BMI088 gyroscope chip model (sora/sim/chip/bmi088_gyro_model.hpp) against
// the data sheet BST-BMI088-DS001 rev 1.3, at the register level and end to
// end with the firmware's own Bmi088Gyro driver over SPI and I2C.
//
// Expected values come from the data sheet (reset values, ODR and range
// tables) and from round(rate_dps * 32768 / range_dps) computed here.
#include <cmath>
#include <cstdint>
#include <string>

#include <gtest/gtest.h>

#include "chip_test_util.hpp"

#include "sora/port/bus.hpp"
#include "sora/port/drivers/bmi088_gyro.hpp"
#include "sora/sim/chip/bmi088_gyro_model.hpp"
#include "sora/sim/chip/fault_injector.hpp"

namespace sora::sim::chip {
namespace {

using namespace test;  // chip_test_util.hpp

constexpr std::uint64_t kUs = 1000;
constexpr std::uint64_t kMs = 1000000;

// §5.5 register addresses, written out independently of model and driver.
constexpr std::uint8_t kChipId = 0x00, kRateXLsb = 0x02, kIntStat1 = 0x0A, kRange = 0x0F,
                       kBandwidth = 0x10, kLpm1 = 0x11, kSoftReset = 0x14, kIntCtrl = 0x15,
                       kIoConf = 0x16, kIoMap = 0x18, kFifoStatus = 0x0E, kFifoConfig0 = 0x3D,
                       kFifoConfig1 = 0x3E, kFifoData = 0x3F;
// FIFO_CONFIG_1 fifo_mode (bits [7:6]): 0x40 FIFO (stop when full), 0x80 STREAM.
constexpr std::uint8_t kModeFifo = 0x40, kModeStream = 0x80;
constexpr std::uint8_t kOverrun = 0x80;  // FIFO_STATUS bit 7
constexpr int kFifoFrames = 100;         // gyro FIFO depth, frames of X, Y, Z
// §5.5.4: +-2000, 1000, 500, 250, 125 deg/s for codes 0..4; 32768 LSB per range.
constexpr double kRangeDps[5] = {2000.0, 1000.0, 500.0, 250.0, 125.0};

std::int16_t expected_counts(double rate_dps, double range_dps) {
  return rounded_counts(rate_dps * 32768.0 / range_dps);
}

struct Rig {
  VirtualClock clock;
  RecordingRate rate;
  Bmi088GyroModel chip{clock, rate};
};

// ------------------------------------------------------------ registers

TEST(Bmi088GyroModel, ResetValuesFollowTheDataSheet) {
  Rig r;
  EXPECT_EQ(rd(r.chip, kChipId), 0x0F);
  EXPECT_EQ(rd(r.chip, kRange), 0x00);
  EXPECT_EQ(rd(r.chip, kBandwidth), 0x80);
  EXPECT_EQ(rd(r.chip, kLpm1), 0x00);
  EXPECT_EQ(rd(r.chip, kIntCtrl), 0x00);
  EXPECT_EQ(rd(r.chip, kIoConf), 0x0F);
  EXPECT_EQ(rd(r.chip, kIoMap), 0x00);
}

TEST(Bmi088GyroModel, ChipIdIsReadOnlyAndBandwidthBit7ReadsOne) {
  Rig r;
  wr(r.chip, kChipId, 0x00);
  EXPECT_EQ(rd(r.chip, kChipId), 0x0F);
  wr(r.chip, kBandwidth, 0x02);
  EXPECT_EQ(rd(r.chip, kBandwidth), 0x82);
  wr(r.chip, kRateXLsb, 0x55);
  EXPECT_NE(rd(r.chip, kRateXLsb), 0x55);
}

TEST(Bmi088GyroModel, SamplesFromPowerOnAt2kHzInNormalMode) {
  Rig r;
  r.rate.base_dps = {100.0, -100.0, 1.0};
  r.clock.advance_ns(10 * kMs);
  rd(r.chip, kIntStat1);
  EXPECT_EQ(r.chip.sensor().samples(), 20u) << "reset ODR code 0: 2000 Hz";
  std::uint8_t b[6] = {};
  ASSERT_EQ(r.chip.read_registers(kRateXLsb, b), Status::ok);
  EXPECT_EQ(le(b), expected_counts(100.0, 2000.0));
  EXPECT_EQ(le(b + 2), expected_counts(-100.0, 2000.0));
  EXPECT_EQ(b[0], static_cast<std::uint16_t>(expected_counts(100.0, 2000.0)) & 0xFF)
      << "LSB at the lower address";
  expect_accounting(r.chip);
}

TEST(Bmi088GyroModel, OdrCodesSetTheSampleRate) {
  const double expected_hz[8] = {2000, 2000, 1000, 400, 200, 100, 200, 100};  // §5.5.5
  for (std::uint8_t code = 0; code < 8; ++code) {
    Rig r;
    wr(r.chip, kBandwidth, code);
    const std::uint64_t before = r.chip.sensor().samples();
    r.clock.advance_ns(100 * kMs);
    rd(r.chip, kIntStat1);
    EXPECT_DOUBLE_EQ(static_cast<double>(r.chip.sensor().samples() - before) / 0.1,
                     expected_hz[code])
        << "code " << int{code};
  }
}

TEST(Bmi088GyroModel, SuspendStopsSampling) {
  Rig r;
  wr(r.chip, kLpm1, 0x80);
  const std::uint64_t before = r.chip.sensor().samples();
  r.clock.advance_ns(10 * kMs);
  rd(r.chip, kIntStat1);
  EXPECT_EQ(r.chip.sensor().samples(), before);
  wr(r.chip, kLpm1, 0x20);  // deep suspend
  r.clock.advance_ns(10 * kMs);
  rd(r.chip, kIntStat1);
  EXPECT_EQ(r.chip.sensor().samples(), before);
  wr(r.chip, kLpm1, 0x00);
  r.clock.advance_ns(1 * kMs);
  rd(r.chip, kIntStat1);
  EXPECT_EQ(r.chip.sensor().samples(), before + 2);
}

TEST(Bmi088GyroModel, SoftResetRestoresResetValuesAfterThirtyMilliseconds) {
  Rig r;
  wr(r.chip, kRange, 0x03);
  wr(r.chip, kBandwidth, 0x05);
  wr(r.chip, kSoftReset, 0x12);  // not the command: nothing happens
  EXPECT_EQ(rd(r.chip, kRange), 0x03);
  wr(r.chip, kSoftReset, 0xB6);
  EXPECT_EQ(rd(r.chip, kChipId), 0x00) << "no answer while the die restarts";
  wr(r.chip, kRange, 0x01);  // lost
  r.clock.advance_ns(30 * kMs - 1);
  EXPECT_EQ(rd(r.chip, kChipId), 0x00);
  r.clock.advance_ns(1);
  EXPECT_EQ(rd(r.chip, kChipId), 0x0F);
  EXPECT_EQ(rd(r.chip, kRange), 0x00);
  EXPECT_EQ(rd(r.chip, kBandwidth), 0x80);
  const std::uint64_t before = r.chip.sensor().samples();
  r.clock.advance_ns(1 * kMs);
  rd(r.chip, kIntStat1);
  EXPECT_EQ(r.chip.sensor().samples(), before + 2) << "back in normal mode at 2000 Hz";
  expect_accounting(r.chip);
}

TEST(Bmi088GyroModel, DataReadyIsNotClearedByReadingButFallsAfterThePulse) {
  Rig r;
  wr(r.chip, kBandwidth, 0x05);  // 100 Hz
  r.clock.advance_ns(10 * kMs);
  EXPECT_EQ(rd(r.chip, kIntStat1), 0x00) << "new-data interrupt not enabled";
  wr(r.chip, kIntCtrl, 0x80);
  r.clock.advance_ns(10 * kMs);  // exactly on the next sample
  EXPECT_EQ(rd(r.chip, kIntStat1), 0x80);
  EXPECT_EQ(rd(r.chip, kIntStat1), 0x80) << "reading does not clear it";
  r.clock.advance_ns(280 * kUs);  // §5.5.3: clears 280..400 us after the sample
  EXPECT_EQ(rd(r.chip, kIntStat1), 0x80) << "the model holds it for the long end";
  r.clock.advance_ns(120 * kUs);
  EXPECT_EQ(rd(r.chip, kIntStat1), 0x00) << "400 us after the sample it has fallen";
}

TEST(Bmi088GyroModel, ReadingAnLsbLocksItsMsbUntilRead) {
  Rig r;
  r.rate.base_dps = {-0.05, 0.0, 0.0};
  r.rate.slope_dps_per_s = {10.0, 0.0, 0.0};  // crosses zero: the MSB flips 0xFF -> 0x00
  wr(r.chip, kRange, 0x04);                   // +-125
  wr(r.chip, kBandwidth, 0x02);               // 1000 Hz
  r.clock.advance_ns(4 * kMs);
  const std::uint8_t lsb = rd(r.chip, kRateXLsb);
  const std::uint64_t t1 = r.rate.last_t_ns;
  r.clock.advance_ns(3 * kMs);
  const std::uint8_t msb = rd(r.chip, kRateXLsb + 1);
  const std::uint64_t t2 = r.rate.last_t_ns;
  const auto u1 = static_cast<std::uint16_t>(expected_counts(r.rate.dps_at(t1).x, 125.0));
  const auto u2 = static_cast<std::uint16_t>(expected_counts(r.rate.dps_at(t2).x, 125.0));
  ASSERT_NE(u1 >> 8, u2 >> 8) << "the test's ramp must change the MSB";
  EXPECT_EQ(lsb, u1 & 0xFF);
  EXPECT_EQ(msb, u1 >> 8) << "the MSB belongs to the LSB's sample (§5.5.2)";
  EXPECT_EQ(rd(r.chip, kRateXLsb + 1), u2 >> 8) << "unlocked once read";
}

TEST(Bmi088GyroModel, RangesQuantiseAndSaturate) {
  for (std::uint8_t code = 0; code < 5; ++code) {
    Rig r;
    const double range = kRangeDps[code];
    r.rate.base_dps = {0.3337 * range, -0.9123 * range, 1.7 * range};
    wr(r.chip, kRange, code);
    r.clock.advance_ns(kMs);
    std::uint8_t b[6] = {};
    ASSERT_EQ(r.chip.read_registers(kRateXLsb, b), Status::ok);
    EXPECT_EQ(le(b), expected_counts(r.rate.base_dps.x, range));
    EXPECT_EQ(le(b + 2), expected_counts(r.rate.base_dps.y, range));
    EXPECT_EQ(le(b + 4), 32767);
    r.rate.base_dps = {-1.7 * range, 0.0, 0.0};
    r.clock.advance_ns(kMs);
    ASSERT_EQ(r.chip.read_registers(kRateXLsb, b), Status::ok);
    EXPECT_EQ(le(b), -32768);
  }
}

// ------------------------------------------------------------ end to end

struct Transport {
  bool spi;
  std::uint8_t i2c_address;
};

class Bmi088GyroEndToEnd : public ::testing::TestWithParam<Transport> {};

TEST_P(Bmi088GyroEndToEnd, DriverProbesResetsConfiguresAndReadsTheQuantisedRate) {
  const Transport t = GetParam();
  VirtualClock clock;
  RecordingRate rate;
  Bmi088GyroModel chip(clock, rate, t.i2c_address);
  VirtualDelay delay(clock);
  port::SpiRegisterBus spi(chip, port::spi_read_bit7);
  port::I2cAddress address = port::I2cAddress::seven_bit<port::I2cAddress::first_general>();
  ASSERT_EQ(port::I2cAddress::from_seven_bit(t.i2c_address, address), Status::ok);
  port::I2cRegisterBus i2c(chip, address);
  port::RegisterBus& bus = t.spi ? static_cast<port::RegisterBus&>(spi) : i2c;
  port::Bmi088Gyro d(bus, delay);
  ASSERT_EQ(d.probe().status, Status::ok);
  ASSERT_EQ(d.reset(), Status::ok);
  EXPECT_GE(delay.total_us() * kUs, Bmi088GyroModel::soft_reset_ns);
  ASSERT_EQ(d.configure({port::Bmi088GyroRange::dps500, port::Bmi088GyroBandwidth::odr400_bw47}),
            Status::ok);
  constexpr std::uint64_t kPeriodNs = 2500000;  // 400 Hz
  // Ramps through the +500 rail at t = (500 - 470.1234) / 250.321 = 0.12 s
  // (odd constants keep values off exact .5 ties).
  rate.base_dps = {-12.3456, 45.6789, 470.1234};
  rate.slope_dps_per_s = {30.123, -60.987, 250.321};
  const std::uint64_t dropped_before = chip.samples_dropped() + chip.samples_held();
  std::uint64_t last_t = 0;
  int saturated = 0;
  constexpr int kSamples = 80;
  for (int i = 0; i < kSamples; ++i) {
    clock.advance_ns(kPeriodNs);
    port::GyroSample out[1] = {};
    port::ReadResult res{};
    ASSERT_EQ(d.read_available(port::Span<port::GyroSample>(out), res), Status::ok);
    ASSERT_EQ(res.samples, 1u);
    const Vec3d dps = rate.dps_at(rate.last_t_ns);
    EXPECT_EQ(out[0].raw.x, expected_counts(dps.x, 500.0));
    EXPECT_EQ(out[0].raw.y, expected_counts(dps.y, 500.0));
    EXPECT_EQ(out[0].raw.z, expected_counts(dps.z, 500.0));
    if (out[0].raw.z == 32767) ++saturated;
    EXPECT_EQ(out[0].dt_ns, kPeriodNs);
    if (i > 0) {
      EXPECT_EQ(rate.last_t_ns - last_t, kPeriodNs);
    }
    last_t = rate.last_t_ns;
  }
  EXPECT_GT(saturated, 0);
  EXPECT_LT(saturated, kSamples);
  EXPECT_EQ(chip.samples_dropped(), dropped_before);
  expect_accounting(chip);
}

INSTANTIATE_TEST_SUITE_P(Transports, Bmi088GyroEndToEnd,
                         ::testing::Values(Transport{true, 0x68}, Transport{false, 0x68},
                                           Transport{false, 0x69}),
                         [](const ::testing::TestParamInfo<Transport>& param_info) {
                           return std::string(param_info.param.spi ? "Spi" : "I2c") +
                                  (param_info.param.i2c_address == 0x68 ? "Sdo2Low" : "Sdo2High");
                         });

TEST(Bmi088GyroModel, FifoResetValuesAndFrameFormat) {
  Rig r;
  EXPECT_EQ(rd(r.chip, kFifoStatus), 0x00);
  EXPECT_EQ(rd(r.chip, kFifoConfig0), 0x00);
  EXPECT_EQ(rd(r.chip, kFifoConfig1), 0x00);
  r.rate.base_dps = {123.4, -56.7, 1999.0};
  r.clock.advance_ns(5 * 500 * kUs);  // 2 kHz from power-on, FIFO off
  EXPECT_EQ(rd(r.chip, kFifoStatus), 0x00) << "fifo_mode 0 stores nothing";
  wr(r.chip, kFifoConfig1, kModeStream);
  r.clock.advance_ns(3 * 500 * kUs);
  EXPECT_EQ(rd(r.chip, kFifoStatus), 3);
  // One burst of two frames: the read port does not auto-increment.
  std::uint8_t b[12] = {};
  ASSERT_EQ(r.chip.read_registers(kFifoData, b), Status::ok);
  for (int f = 0; f < 2; ++f) {
    EXPECT_EQ(le(b + 6 * f), expected_counts(123.4, 2000.0));
    EXPECT_EQ(le(b + 6 * f + 2), expected_counts(-56.7, 2000.0));
    EXPECT_EQ(le(b + 6 * f + 4), expected_counts(1999.0, 2000.0));
  }
  EXPECT_EQ(rd(r.chip, kFifoStatus), 1) << "a frame read leaves the FIFO";
  expect_accounting(r.chip);
  wr(r.chip, kFifoConfig1, kModeStream);
  EXPECT_EQ(rd(r.chip, kFifoStatus), 0x00) << "writing FIFO_CONFIG_1 empties the FIFO";
  expect_accounting(r.chip);
}

TEST(Bmi088GyroModel, FifoOverrunStreamKeepsTheNewestFifoModeTheOldest) {
  for (const std::uint8_t mode : {kModeStream, kModeFifo}) {
    SCOPED_TRACE(mode == kModeStream ? "STREAM" : "FIFO");
    Rig r;
    wr(r.chip, kBandwidth, 0x05);  // 100 Hz: sample n lands at n * 10 ms
    r.rate.slope_dps_per_s = {100.0, 0.0, 0.0};
    wr(r.chip, kFifoConfig1, mode);
    const std::uint64_t dropped_before = r.chip.samples_dropped();
    r.clock.advance_ns((kFifoFrames + 5) * 10 * kMs);
    EXPECT_EQ(rd(r.chip, kFifoStatus), kOverrun | kFifoFrames);
    EXPECT_EQ(r.chip.samples_dropped() - dropped_before, 5u);
    expect_accounting(r.chip);
    std::uint8_t f[6] = {};
    ASSERT_EQ(r.chip.read_registers(kFifoData, f), Status::ok);
    // STREAM dropped samples 1..5, so the oldest held is sample 6; FIFO mode
    // refused samples 101..105, so the oldest is sample 1.
    const double t_s = (mode == kModeStream ? 6 : 1) * 0.010;
    EXPECT_EQ(le(f), expected_counts(100.0 * t_s, 2000.0));
    EXPECT_EQ(rd(r.chip, kFifoStatus), kOverrun | (kFifoFrames - 1))
        << "the overrun flag is not cleared by reading";
    wr(r.chip, kFifoConfig1, mode);
    EXPECT_EQ(rd(r.chip, kFifoStatus), 0x00) << "FIFO_CONFIG_1 write clears it";
    expect_accounting(r.chip);
  }
}

TEST(Bmi088GyroModel, APartReadFrameLeavesTheRestToTheNextRead) {
  Rig r;
  wr(r.chip, kFifoConfig1, kModeStream);
  r.rate.base_dps = {1000.0, 0.0, -1000.0};
  r.clock.advance_ns(2 * 500 * kUs);
  std::uint8_t part[2] = {};
  ASSERT_EQ(r.chip.read_registers(kFifoData, part), Status::ok);
  EXPECT_EQ(rd(r.chip, kFifoStatus), 1) << "only whole frames are counted";
  EXPECT_EQ(r.chip.samples_held(), 2u);
  std::uint8_t rest[4] = {};
  ASSERT_EQ(r.chip.read_registers(kFifoData, rest), Status::ok);
  EXPECT_EQ(le(rest + 2), expected_counts(-1000.0, 2000.0)) << "Z of the first frame";
  EXPECT_EQ(r.chip.samples_held(), 1u);
  expect_accounting(r.chip);
}

TEST(Bmi088GyroModel, PollingFasterThanTheDrdyPulseNeverReadsASampleTwice) {
  // gyro_drdy is not cleared by a read (a status-polling driver that polls
  // twice inside its 280..400 us pulse would get the same sample twice);
  // the driver reads the FIFO instead, whose frames leave when read.
  Rig r;
  VirtualDelay delay(r.clock);
  port::SpiRegisterBus spi(r.chip);
  port::Bmi088Gyro d(spi, delay);
  ASSERT_EQ(d.reset(), Status::ok);
  ASSERT_EQ(d.configure({port::Bmi088GyroRange::dps2000, port::Bmi088GyroBandwidth::odr100_bw12}),
            Status::ok);
  r.rate.base_dps = {5.0, 6.0, 7.0};
  const std::uint64_t read_before = r.chip.samples_read();
  for (int period = 0; period < 5; ++period) {
    r.clock.advance_ns(10 * kMs);
    port::GyroSample a[1] = {};
    port::ReadResult res{};
    ASSERT_EQ(d.read_available(port::Span<port::GyroSample>(a), res), Status::ok);
    ASSERT_EQ(res.samples, 1u);
    EXPECT_EQ(a[0].raw.x, expected_counts(5.0, 2000.0));
    // Polled again 200 us and 500 us later: inside and after the drdy pulse.
    for (const std::uint64_t wait_us : {200u, 300u}) {
      r.clock.advance_ns(wait_us * kUs);
      port::GyroSample b[1] = {};
      ASSERT_EQ(d.read_available(port::Span<port::GyroSample>(b), res), Status::ok);
      EXPECT_EQ(res.samples, 0u) << "nothing new " << wait_us << " us on";
      EXPECT_TRUE(d.configured());
    }
  }
  EXPECT_EQ(r.chip.samples_read() - read_before, 5u) << "each sample read exactly once";
  expect_accounting(r.chip);
}

TEST(Bmi088GyroModel, DriverReportsFifoOverrunAsALowerBoundOfTheLoss) {
  Rig r;
  VirtualDelay delay(r.clock);
  port::I2cRegisterBus i2c(r.chip, port::I2cAddress::seven_bit<0x68>());
  port::Bmi088Gyro d(i2c, delay);
  ASSERT_EQ(d.reset(), Status::ok);
  ASSERT_EQ(d.configure({port::Bmi088GyroRange::dps1000, port::Bmi088GyroBandwidth::odr1000_bw116}),
            Status::ok);
  const std::uint64_t dropped_before = r.chip.samples_dropped();
  r.rate.base_dps = {-200.0, 300.0, 400.0};
  r.clock.advance_ns((kFifoFrames + 20) * kMs);  // 1 kHz: 20 frames overwritten
  port::GyroSample out[128] = {};
  port::ReadResult res{};
  ASSERT_EQ(d.read_available(port::Span<port::GyroSample>(out), res), Status::data_loss);
  EXPECT_TRUE(res.overflow);
  EXPECT_EQ(res.samples, static_cast<std::size_t>(kFifoFrames));
  EXPECT_EQ(out[kFifoFrames - 1].raw.z, expected_counts(400.0, 1000.0));
  const std::uint64_t dropped = r.chip.samples_dropped() - dropped_before;
  EXPECT_EQ(dropped, 20u);
  EXPECT_GE(res.lost, 1u);
  EXPECT_LE(res.lost, dropped) << "a lower bound, never more than the chip lost";
  expect_accounting(r.chip);
  // The flag was cleared: the next read is clean.
  r.clock.advance_ns(3 * kMs);
  ASSERT_EQ(d.read_available(port::Span<port::GyroSample>(out), res), Status::ok);
  EXPECT_EQ(res.samples, 3u);
  EXPECT_FALSE(res.overflow);
  // A span smaller than the FIFO: the rest waits (more), nothing lost.
  r.clock.advance_ns(5 * kMs);
  ASSERT_EQ(d.read_available(port::Span<port::GyroSample>(out, 2), res), Status::ok);
  EXPECT_EQ(res.samples, 2u);
  EXPECT_TRUE(res.more);
  ASSERT_EQ(d.read_available(port::Span<port::GyroSample>(out), res), Status::ok);
  EXPECT_EQ(res.samples, 3u);
  EXPECT_FALSE(res.more);
  expect_accounting(r.chip);
}

// Probe, reset, every range and ODR, overflow, NACK during configure, corrupt
// bytes and a reset mid-stream: the typed suite, chip_suite_test.cpp.

}  // namespace
}  // namespace sora::sim::chip
