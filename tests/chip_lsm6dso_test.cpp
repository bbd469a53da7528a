// SPDX-License-Identifier: MIT
// The LSM6DSO model (sora/sim/chip/lsm6dso_model.hpp) against DS12140 rev 2
// at the register level, then end to end with the firmware's own driver
// (sora/port/drivers/lsm6dso.hpp) over SPI and I2C. Expected values come
// from the datasheet tables written out here, never from the model.
#include <cmath>
#include <cstdint>

#include <gtest/gtest.h>

#include "chip_test_util.hpp"

#include "sora/port/bus.hpp"
#include "sora/port/drivers/lsm6dso.hpp"
#include "sora/sim/chip/fault_injector.hpp"
#include "sora/sim/chip/lsm6dso_model.hpp"

namespace sora::sim::chip {
namespace {

// chip_test_util.hpp
using test::kPi;
using test::kRadPerDeg;
using test::le;

// Datasheet facts, written independently of the model and the driver.
constexpr std::uint8_t kWhoAmI = 0x0F, kCtrl2G = 0x11, kCtrl3C = 0x12, kCtrl5C = 0x14;
constexpr std::uint8_t kFuncCfg = 0x01, kPinCtrl = 0x02, kCtrl9Xl = 0x18, kStatus = 0x1E;
constexpr std::uint8_t kFifoCtrl1 = 0x07, kFifoCtrl2 = 0x08, kFifoCtrl3 = 0x09, kFifoCtrl4 = 0x0A;
constexpr std::uint8_t kOutXLG = 0x22, kFifoStatus1 = 0x3A, kFifoStatus2 = 0x3B, kFifoTag = 0x78;
constexpr std::uint8_t kBdu = 0x40, kIfInc = 0x04, kSwReset = 0x01, kBoot = 0x80;
constexpr std::uint8_t kGda = 0x02;
constexpr std::uint8_t kWtmIa = 0x80, kOvrIa = 0x40, kFullIa = 0x20, kOvrLatched = 0x08;
constexpr std::size_t kFifoWords = 512;  // 3 KiB of 6-byte data
/// ODR_G codes 1..10 (§9.13 Table 52), Hz.
constexpr double kOdrHz[11] = {0, 12.5, 26, 52, 104, 208, 416, 833, 1660, 3330, 6660};
/// G_So (§4.1 Table 2), mdps/LSB, for FS 125/250/500/1000/2000.
constexpr double kMdpsPerLsb[5] = {4.375, 8.75, 17.50, 35.0, 70.0};

std::uint64_t period_ns(std::uint8_t odr_code) {
  return static_cast<std::uint64_t>(std::llround(1e9 / kOdrHz[odr_code]));
}
std::int16_t expected_counts(double rate_dps, double mdps_per_lsb) {
  const double lsb = rate_dps * 1000.0 / mdps_per_lsb;
  if (lsb >= 32767.5) return 32767;
  if (lsb <= -32768.5) return -32768;
  return static_cast<std::int16_t>(std::lround(lsb));
}
/// Tag byte of a gyroscope word: sensor 0x01 in 7:3, TAG_CNT in 2:1, bit 0
/// makes the byte's parity even (the model's stated, unconfirmed rule).
std::uint8_t gyro_tag(unsigned cnt) {
  const unsigned t = (0x01u << 3) | ((cnt & 3u) << 1);
  unsigned ones = 0;
  for (unsigned v = t; v != 0; v >>= 1) ones += v & 1u;
  return static_cast<std::uint8_t>(t | (ones & 1u));
}

/// A rate that changes every sample: x = base + step * n deg/s at the n-th
/// tick after t0 (n from the tick time, so a test can predict each sample).
class RampRate final : public RateInput {
 public:
  RampRate(double base_dps, double step_dps, std::uint64_t t0_ns, std::uint64_t period_ns)
      : base_(base_dps), step_(step_dps), t0_(t0_ns), period_(period_ns) {}
  static double x_dps(double base, double step, std::uint64_t n) {
    return base + step * static_cast<double>(n);
  }
  double x_at(std::uint64_t n) const { return x_dps(base_, step_, n); }
  Vec3d rate_rad_s(std::uint64_t t_ns) override {
    const std::uint64_t n = (t_ns - t0_ + period_ / 2) / period_;
    const double x = x_at(n);
    return {x * kRadPerDeg, -0.5 * x * kRadPerDeg, 3.0 * kRadPerDeg};
  }
  void restart(std::uint64_t t0_ns, std::uint64_t p_ns) {
    t0_ = t0_ns;
    period_ = p_ns;
  }

 private:
  double base_, step_;
  std::uint64_t t0_, period_;
};

struct Rig {
  VirtualClock clock;
  HeldRate rate;
  Lsm6dsoModel chip{clock, rate};
  std::uint8_t rd(std::uint8_t reg) {
    std::uint8_t v[1] = {0};
    EXPECT_EQ(chip.read_registers(reg, v), Status::ok);
    return v[0];
  }
  void wr(std::uint8_t reg, std::uint8_t v) {
    const std::uint8_t d[1] = {v};
    ASSERT_EQ(chip.write_registers(reg, d), Status::ok);
  }
};

void expect_accounted(Lsm6dsoModel& chip) {
  EXPECT_EQ(chip.samples_generated(),
            chip.samples_read() + chip.samples_held() + chip.samples_dropped())
      << "generated = read + held + dropped";
}

// ------------------------------------------------------------ registers

TEST(Lsm6dsoModel, ResetValuesAndReadOnlyWhoAmI) {
  Rig r;
  EXPECT_EQ(r.rd(kWhoAmI), 0x6C);
  r.wr(kWhoAmI, 0x00);
  EXPECT_EQ(r.rd(kWhoAmI), 0x6C) << "WHO_AM_I is read-only";
  EXPECT_EQ(r.rd(kCtrl3C), 0x04) << "CTRL3_C resets with IF_INC = 1";
  EXPECT_EQ(r.rd(kPinCtrl), 0x3F);
  EXPECT_EQ(r.rd(kCtrl9Xl), 0xE0);
  for (std::uint8_t reg : {kFuncCfg, kFifoCtrl1, kFifoCtrl2, kFifoCtrl3, kFifoCtrl4, kCtrl2G,
                           kStatus, kFifoStatus1, kFifoStatus2}) {
    EXPECT_EQ(r.rd(reg), 0x00) << "register 0x" << std::hex << int{reg};
  }
  r.wr(kStatus, 0xFF);
  EXPECT_EQ(r.rd(kStatus), 0x00) << "STATUS_REG is read-only";
}

TEST(Lsm6dsoModel, SwResetSelfClearsAfterTheResetTimeAndRestoresDefaults) {
  Rig r;
  r.wr(kCtrl2G, 0x54);
  r.wr(kFifoCtrl4, 0x06);
  r.wr(kCtrl3C, kSwReset);
  // 50 us: the model's stated assumption (DS12140 gives no figure).
  constexpr std::uint64_t kResetNs = 50000;
  EXPECT_EQ(r.rd(kCtrl3C), 0x05) << "SW_RESET reads 1 while the reset runs";
  r.clock.advance_ns(kResetNs - 1);
  EXPECT_EQ(r.rd(kCtrl3C), 0x05);
  r.wr(kCtrl2G, 0x11);  // ignored while resetting
  r.clock.advance_ns(1);
  EXPECT_EQ(r.rd(kCtrl3C), 0x04);
  EXPECT_EQ(r.rd(kCtrl2G), 0x00);
  EXPECT_EQ(r.rd(kFifoCtrl4), 0x00);
}

TEST(Lsm6dsoModel, BootSelfClearsAndKeepsTheControlRegisters) {
  Rig r;
  r.wr(kCtrl2G, 0x54);
  r.wr(kCtrl3C, kBoot | kBdu | kIfInc);
  EXPECT_EQ(r.rd(kCtrl3C), kBoot | kBdu | kIfInc);
  r.clock.advance_ns(10000000);  // 10 ms, the model's stated assumption
  EXPECT_EQ(r.rd(kCtrl3C), kBdu | kIfInc);
  EXPECT_EQ(r.rd(kCtrl2G), 0x54);
}

TEST(Lsm6dsoModel, I2cAddressFollowsSa0) {
  VirtualClock clock;
  HeldRate rate;
  Lsm6dsoModel low(clock, rate);
  Lsm6dsoModel high(clock, rate, Lsm6dsoSa0::high);
  std::uint8_t v = 0;
  port::I2cRegisterBus at6a_low(low, port::I2cAddress::seven_bit<0x6A>()),
      at6b_low(low, port::I2cAddress::seven_bit<0x6B>()),
      at6a_high(high, port::I2cAddress::seven_bit<0x6A>()),
      at6b_high(high, port::I2cAddress::seven_bit<0x6B>());
  EXPECT_EQ(at6a_low.read_u8(kWhoAmI, v), Status::ok);
  EXPECT_EQ(v, 0x6C);
  EXPECT_EQ(at6b_low.read_u8(kWhoAmI, v), Status::unavailable);
  EXPECT_EQ(at6a_high.read_u8(kWhoAmI, v), Status::unavailable);
  EXPECT_EQ(at6b_high.read_u8(kWhoAmI, v), Status::ok);
}

TEST(Lsm6dsoModel, FuncCfgAccessSwitchesToPagesWithTheirOwnRegisters) {
  Rig r;
  r.wr(kFuncCfg, 0x80);  // embedded functions page
  EXPECT_NE(r.rd(kWhoAmI), 0x6C) << "user registers are not visible in the embedded page";
  r.wr(kCtrl2G, 0x55);  // lands in the page, not in CTRL2_G
  EXPECT_EQ(r.rd(kCtrl2G), 0x55);
  r.wr(kFuncCfg, 0x40);  // sensor-hub page: a third file
  EXPECT_EQ(r.rd(kCtrl2G), 0x00);
  r.wr(kFuncCfg, 0x00);
  EXPECT_EQ(r.rd(kWhoAmI), 0x6C);
  EXPECT_EQ(r.rd(kCtrl2G), 0x00) << "the page write did not reach CTRL2_G";
  r.clock.advance_ns(1000000000);
  EXPECT_EQ(r.chip.samples_generated(), 0u) << "the gyroscope stayed powered down";
  r.wr(kFuncCfg, 0x80);
  EXPECT_EQ(r.rd(kCtrl2G), 0x55) << "the embedded page kept its value";
}

TEST(Lsm6dsoModel, IfIncZeroKeepsTheAddressForTheWholeBurst) {
  Rig r;
  std::uint8_t two[2] = {};
  ASSERT_EQ(r.chip.read_registers(kWhoAmI, two), Status::ok);
  EXPECT_EQ(two[0], 0x6C);
  EXPECT_EQ(two[1], 0x00) << "IF_INC = 1: CTRL1_XL follows";
  r.wr(kCtrl3C, 0x00);
  ASSERT_EQ(r.chip.read_registers(kWhoAmI, two), Status::ok);
  EXPECT_EQ(two[1], 0x6C) << "IF_INC = 0: WHO_AM_I again";
  const std::uint8_t w[2] = {0x11, 0x22};
  ASSERT_EQ(r.chip.write_registers(kFifoCtrl1, w), Status::ok);
  EXPECT_EQ(r.rd(kFifoCtrl1), 0x22);
  EXPECT_EQ(r.rd(kFifoCtrl2), 0x00);
}

TEST(Lsm6dsoModel, EveryOdrCodeAndFullScaleQuantisesAtItsRate) {
  const double rate_dps = 100.3;
  // FS bits of CTRL2_G: FS_125 (bit 1), FS_G 00/01/10/11 (bits 3:2); FS_125
  // wins even with FS_G = 11.
  const std::uint8_t fs_bits[6] = {0x02, 0x00, 0x04, 0x08, 0x0C, 0x0E};
  const int fs_index[6] = {0, 1, 2, 3, 4, 0};
  for (std::uint8_t odr = 1; odr <= 10; ++odr) {
    for (int f = 0; f < 6; ++f) {
      Rig r;
      r.rate.set({rate_dps * kRadPerDeg, -rate_dps * kRadPerDeg, 0.0});
      r.wr(kCtrl2G, static_cast<std::uint8_t>(odr << 4 | fs_bits[f]));
      r.clock.advance_ns(period_ns(odr) - 1);
      EXPECT_EQ(r.rd(kStatus) & kGda, 0) << "no sample before one period, ODR code " << int{odr};
      r.clock.advance_ns(1);
      EXPECT_EQ(r.rd(kStatus) & kGda, kGda) << "ODR code " << int{odr};
      std::uint8_t b[6] = {};
      ASSERT_EQ(r.chip.read_registers(kOutXLG, b), Status::ok);
      const double s = kMdpsPerLsb[fs_index[f]];
      EXPECT_EQ(le(b), expected_counts(rate_dps, s)) << "FS index " << f;
      EXPECT_EQ(le(b + 2), expected_counts(-rate_dps, s));
      EXPECT_EQ(le(b + 4), 0);
    }
  }
  for (int off : {0, 11, 12, 15}) {  // power-down and the codes that are not allowed
    Rig r;
    r.wr(kCtrl2G, static_cast<std::uint8_t>(off << 4));
    r.clock.advance_ns(1000000000);
    EXPECT_EQ(r.rd(kStatus), 0) << "ODR code " << off;
    EXPECT_EQ(r.chip.samples_generated(), 0u);
  }
}

TEST(Lsm6dsoModel, SaturatesAtTheRails) {
  Rig r;
  r.rate.set({2500.0 * kRadPerDeg, -2500.0 * kRadPerDeg, 1999.0 * kRadPerDeg});
  r.wr(kCtrl2G, 0x7C);  // 833 Hz, 2000 dps
  r.clock.advance_ns(period_ns(7));
  std::uint8_t b[6] = {};
  ASSERT_EQ(r.chip.read_registers(kOutXLG, b), Status::ok);
  EXPECT_EQ(le(b), 32767);
  EXPECT_EQ(le(b + 2), -32768);
  EXPECT_EQ(le(b + 4), expected_counts(1999.0, 70.0));
}

TEST(Lsm6dsoModel, GdaClearsWhenAHighByteIsRead) {
  Rig r;
  r.wr(kCtrl2G, 0x40);  // 104 Hz
  r.clock.advance_ns(period_ns(4));
  EXPECT_EQ(r.rd(kStatus), kGda);
  EXPECT_EQ(r.rd(kStatus), kGda) << "reading STATUS_REG does not clear GDA";
  r.rd(kOutXLG);  // a low byte
  EXPECT_EQ(r.rd(kStatus), kGda);
  r.rd(kOutXLG + 3);  // OUTY_H_G
  EXPECT_EQ(r.rd(kStatus), 0);
}

/// X_L in one transaction, a new sample, then X_H..Z_H: with BDU the five
/// bytes are the first sample's; without it X tears.
void split_read(bool bdu, std::int16_t expect_x_second, std::int16_t& x, std::int16_t& z) {
  Rig r;
  r.wr(kCtrl3C, static_cast<std::uint8_t>((bdu ? kBdu : 0) | kIfInc));
  r.rate.set({1.0 * kRadPerDeg, 0.0, 2.0 * kRadPerDeg});  // 1000/8.75: x = 114, z = 229
  r.wr(kCtrl2G, 0x40);                                    // 104 Hz, 250 dps
  r.clock.advance_ns(period_ns(4));
  std::uint8_t b[6] = {};
  ASSERT_EQ(r.chip.read_registers(kOutXLG, port::ByteSpan(b, 1)), Status::ok);
  r.rate.set({-300.0 * kRadPerDeg, 0.0, -5.0 * kRadPerDeg});
  r.clock.advance_ns(period_ns(4));
  ASSERT_EQ(r.chip.read_registers(kOutXLG + 1, port::ByteSpan(b + 1, 5)), Status::ok);
  x = le(b);
  z = le(b + 4);
  std::uint8_t again[6] = {};
  ASSERT_EQ(r.chip.read_registers(kOutXLG, again), Status::ok);
  EXPECT_EQ(le(again), expect_x_second) << "the second sample after the block is released";
  expect_accounted(r.chip);
}

TEST(Lsm6dsoModel, BduKeepsASplitBurstOnOneSample) {
  std::int16_t x = 0, z = 0;
  split_read(true, expected_counts(-300.0, 8.75), x, z);
  EXPECT_EQ(x, expected_counts(1.0, 8.75));
  EXPECT_EQ(z, expected_counts(2.0, 8.75));
  split_read(false, expected_counts(-300.0, 8.75), x, z);
  const std::int16_t first = expected_counts(1.0, 8.75), second = expected_counts(-300.0, 8.75);
  const auto torn = static_cast<std::int16_t>((first & 0xFF) | (second & 0xFF00));
  EXPECT_EQ(x, torn) << "BDU = 0: low byte of one sample, high byte of the next";
  EXPECT_EQ(z, expected_counts(-5.0, 8.75));
}

TEST(Lsm6dsoModel, RoundingWrapsTheGyroBurst) {
  Rig r;
  r.rate.set({10.0 * kRadPerDeg, 20.0 * kRadPerDeg, 30.0 * kRadPerDeg});
  r.wr(kCtrl2G, 0x40);
  r.clock.advance_ns(period_ns(4));
  std::uint8_t b[12] = {};
  ASSERT_EQ(r.chip.read_registers(kOutXLG, b), Status::ok);
  EXPECT_EQ(le(b + 6), 0) << "no rounding: the accelerometer (off) follows";
  r.wr(kCtrl5C, 0x40);  // ROUNDING = 10: gyroscope
  ASSERT_EQ(r.chip.read_registers(kOutXLG, b), Status::ok);
  for (int a = 0; a < 3; ++a) {
    EXPECT_EQ(le(b + 2 * a), expected_counts(10.0 * (a + 1), 8.75));
    EXPECT_EQ(le(b + 6 + 2 * a), le(b + 2 * a)) << "27h wraps to 22h";
  }
}

// ----------------------------------------------------------------- FIFO

struct FifoRig {
  VirtualClock clock;
  std::uint8_t odr;
  RampRate rate;
  Lsm6dsoModel chip{clock, rate};
  explicit FifoRig(std::uint8_t odr_code, std::uint8_t mode = 0x06, std::uint8_t bdr_code = 0)
      : odr(odr_code), rate(5.0, 1.0, 0, period_ns(odr_code)) {
    wr(kFifoCtrl3, static_cast<std::uint8_t>((bdr_code == 0 ? odr_code : bdr_code) << 4));
    wr(kFifoCtrl4, mode);
    wr(kCtrl2G, static_cast<std::uint8_t>(odr_code << 4 | 0x0C));  // 2000 dps
  }
  void wr(std::uint8_t reg, std::uint8_t v) {
    const std::uint8_t d[1] = {v};
    EXPECT_EQ(chip.write_registers(reg, d), Status::ok);
  }
  std::uint8_t rd(std::uint8_t reg) {
    std::uint8_t v[1] = {0};
    EXPECT_EQ(chip.read_registers(reg, v), Status::ok);
    return v[0];
  }
  void samples(std::uint64_t n) { clock.advance_ns(n * period_ns(odr)); }
  std::size_t level() {
    std::uint8_t st[2] = {};
    EXPECT_EQ(chip.read_registers(kFifoStatus1, st), Status::ok);
    return static_cast<std::size_t>(st[0]) | (static_cast<std::size_t>(st[1] & 0x03) << 8);
  }
  /// X counts of the n-th sample (from 1).
  std::int16_t x_of(std::uint64_t n) const {
    return expected_counts(RampRate::x_dps(5.0, 1.0, n), 70.0);
  }
};

TEST(Lsm6dsoModel, FifoWordIsTagThenLittleEndianData) {
  FifoRig f(4);
  f.samples(3);
  EXPECT_EQ(f.level(), 3u);
  for (unsigned k = 0; k < 3; ++k) {
    std::uint8_t w[7] = {};
    ASSERT_EQ(f.chip.read_registers(kFifoTag, w), Status::ok);
    EXPECT_EQ(w[0], gyro_tag(k)) << "word " << k;
    EXPECT_EQ(le(w + 1), f.x_of(k + 1));
    EXPECT_EQ(le(w + 3), expected_counts(-0.5 * RampRate::x_dps(5.0, 1.0, k + 1), 70.0));
    EXPECT_EQ(le(w + 5), expected_counts(3.0, 70.0));
    EXPECT_EQ(f.level(), 2u - k) << "reading 7Eh removes the word";
  }
  std::uint8_t empty[7] = {0xAA};
  ASSERT_EQ(f.chip.read_registers(kFifoTag, empty), Status::ok);
  EXPECT_EQ(empty[0], 0x00) << "an empty FIFO reads 00";
  expect_accounted(f.chip);
  EXPECT_EQ(f.chip.samples_read(), 3u);
}

TEST(Lsm6dsoModel, FifoBurstRollsBackFrom7EhTo78h) {
  FifoRig f(4);
  f.samples(3);
  std::uint8_t w[21] = {};
  ASSERT_EQ(f.chip.read_registers(kFifoTag, w), Status::ok);
  for (unsigned k = 0; k < 3; ++k) {
    EXPECT_EQ(w[7 * k], gyro_tag(k));
    EXPECT_EQ(le(w + 7 * k + 1), f.x_of(k + 1));
  }
  EXPECT_EQ(f.level(), 0u);
  expect_accounted(f.chip);
}

TEST(Lsm6dsoModel, FifoWithIfIncZeroRepeatsTheTagAndKeepsTheWord) {
  FifoRig f(4);
  f.samples(1);
  f.wr(kCtrl3C, 0x00);
  std::uint8_t w[7] = {};
  ASSERT_EQ(f.chip.read_registers(kFifoTag, w), Status::ok);
  for (std::uint8_t b : w) EXPECT_EQ(b, gyro_tag(0));
  EXPECT_EQ(f.rd(kFifoStatus1), 1) << "the word was not removed";
  std::uint8_t st[2] = {};
  ASSERT_EQ(f.chip.read_registers(kFifoStatus1, st), Status::ok);
  EXPECT_EQ(st[1], 1) << "IF_INC = 0: FIFO_STATUS1 twice";
}

TEST(Lsm6dsoModel, FifoModeStopsWhenFullAndLatchesTheOverrun) {
  FifoRig f(10, 0x01);  // FIFO mode, 6.66 kHz
  f.samples(kFifoWords - 2);
  EXPECT_EQ(f.rd(kFifoStatus2) & (kOvrIa | kFullIa), 0);
  f.samples(1);
  EXPECT_EQ(f.rd(kFifoStatus2) & (kOvrIa | kFullIa | kOvrLatched), kFullIa)
      << "full at the next ODR";
  f.samples(1);
  EXPECT_EQ(f.rd(kFifoStatus2) & (kOvrIa | kOvrLatched), kOvrIa)
      << "completely filled, nothing lost";
  f.samples(8);
  std::uint8_t st[2] = {};
  ASSERT_EQ(f.chip.read_registers(kFifoStatus1, st), Status::ok);
  EXPECT_EQ(st[0], 0x00) << "DIFF_FIFO = 512 = 0x200";
  EXPECT_EQ(st[1], kOvrIa | kFullIa | kOvrLatched | 0x02);
  EXPECT_EQ(f.rd(kFifoStatus2) & kOvrLatched, 0) << "FIFO_OVR_LATCHED clears when read";
  EXPECT_EQ(f.chip.samples_dropped(), 8u) << "FIFO mode discards the new samples";
  std::uint8_t w[7] = {};
  ASSERT_EQ(f.chip.read_registers(kFifoTag, w), Status::ok);
  EXPECT_EQ(le(w + 1), f.x_of(1)) << "the oldest word is kept";
  expect_accounted(f.chip);
}

TEST(Lsm6dsoModel, ContinuousModeOverwritesTheOldest) {
  FifoRig f(10);
  f.samples(kFifoWords + 3);
  EXPECT_EQ(f.level(), kFifoWords);
  EXPECT_EQ(f.chip.samples_dropped(), 3u);
  std::uint8_t w[7] = {};
  ASSERT_EQ(f.chip.read_registers(kFifoTag, w), Status::ok);
  EXPECT_EQ(le(w + 1), f.x_of(4));
  EXPECT_EQ(w[0], gyro_tag(3)) << "TAG_CNT of the 4th batched word";
  expect_accounted(f.chip);
}

TEST(Lsm6dsoModel, WatermarkAndStopOnWatermark) {
  FifoRig f(8, 0x01);
  f.wr(kFifoCtrl1, 10);
  f.samples(9);
  EXPECT_EQ(f.rd(kFifoStatus2) & kWtmIa, 0);
  f.samples(1);
  EXPECT_EQ(f.rd(kFifoStatus2) & kWtmIa, kWtmIa);
  f.wr(kFifoCtrl1, 0x2C);  // WTM = 0x12C = 300 with WTM8
  f.wr(kFifoCtrl2, 0x01);
  EXPECT_EQ(f.rd(kFifoStatus2) & kWtmIa, 0) << "WTM is 9 bits";
  f.wr(kFifoCtrl2, 0x80);  // STOP_ON_WTM, WTM = 0x2C = 44
  f.samples(40);
  EXPECT_EQ(f.level(), 44u) << "depth limited to the watermark";
  EXPECT_EQ(f.rd(kFifoStatus2) & (kOvrIa | kWtmIa), kOvrIa | kWtmIa);
  EXPECT_EQ(f.chip.samples_dropped(), 6u);
  expect_accounted(f.chip);
}

TEST(Lsm6dsoModel, BypassEmptiesTheFifoAndBatchRateDecimates) {
  FifoRig f(7, 0x06, 5);  // ODR 833 Hz, BDR 208 Hz: every 4th sample
  f.samples(8);
  EXPECT_EQ(f.level(), 2u);
  std::uint8_t w[14] = {};
  ASSERT_EQ(f.chip.read_registers(kFifoTag, w), Status::ok);
  EXPECT_EQ(le(w + 1), f.x_of(1));
  EXPECT_EQ(le(w + 8), f.x_of(5));
  f.samples(4);
  EXPECT_EQ(f.level(), 1u);
  f.wr(kFifoCtrl4, 0x00);
  EXPECT_EQ(f.level(), 0u) << "bypass empties the FIFO";
  f.samples(8);
  EXPECT_EQ(f.level(), 0u) << "and stays off";
  expect_accounted(f.chip);
}

// ------------------------------------------------- end to end, the driver
// Probe, reset, every range and ODR, overflow, NACK during configure, corrupt
// bytes and a reset mid-stream: the typed suite, chip_suite_test.cpp.

enum class Transport { spi, i2c };

struct DriverRig {
  VirtualClock clock;
  VirtualDelay delay{clock};
  RampRate rate;
  Lsm6dsoModel chip{clock, rate};
  FaultInjector faults{chip};
  port::SpiRegisterBus spi{faults, port::spi_read_bit7};
  port::I2cRegisterBus i2c{faults, port::I2cAddress::seven_bit<0x6A>(), port::i2c_plain};
  port::Lsm6dso driver;

  /// A ramp x = base + step * n deg/s (step 0: a constant rate).
  DriverRig(Transport t, double base_dps = 10.0, double step_dps = 0.0, std::uint64_t p_ns = 1)
      : rate(base_dps, step_dps, 0, p_ns),
        driver(t == Transport::spi ? static_cast<port::RegisterBus&>(spi) : i2c, delay) {}
  /// Probe, reset, configure; returns the time the gyroscope was switched on.
  std::uint64_t bring_up(const port::Lsm6dsoConfig& cfg) {
    EXPECT_EQ(driver.probe().status, Status::ok);
    EXPECT_EQ(driver.reset(), Status::ok);
    const std::uint64_t t_on = clock.now_ns();  // configure waits for nothing
    EXPECT_EQ(driver.configure(cfg), Status::ok);
    return t_on;
  }
};

class Lsm6dsoDriver : public ::testing::TestWithParam<Transport> {};

TEST_P(Lsm6dsoDriver, RegisterSamplesEqualTheQuantisedRamp) {
  const std::uint64_t p = period_ns(5);  // 208 Hz
  DriverRig r(GetParam(), -40.0, 7.3, p);
  RampRate& rate = r.rate;
  const std::uint64_t t_on =
      r.bring_up({port::Lsm6dsoFullScale::dps500, port::Lsm6dsoOdr::hz208, false});
  rate.restart(t_on, p);
  r.clock.advance_to_ns(t_on);
  for (std::uint64_t n = 1; n <= 20; ++n) {
    r.clock.advance_ns(p);
    port::GyroSample s[2] = {};
    port::ReadResult res{};
    ASSERT_EQ(r.driver.read_available(port::Span<port::GyroSample>(s), res), Status::ok);
    ASSERT_EQ(res.samples, 1u) << "sample " << n;
    EXPECT_EQ(s[0].raw.x, expected_counts(rate.x_at(n), 17.50));
    EXPECT_EQ(s[0].raw.y, expected_counts(-0.5 * rate.x_at(n), 17.50));
    EXPECT_EQ(s[0].raw.z, expected_counts(3.0, 17.50));
    ASSERT_EQ(r.driver.read_available(port::Span<port::GyroSample>(s), res), Status::ok);
    EXPECT_EQ(res.samples, 0u) << "GDA cleared by the read: no sample twice";
  }
  expect_accounted(r.chip);
  EXPECT_EQ(r.chip.samples_read(), 20u);
}

TEST_P(Lsm6dsoDriver, FifoSamplesEqualTheQuantisedRampAndSaturate) {
  const std::uint64_t p = period_ns(7);      // 833 Hz
  DriverRig r(GetParam(), 2200.0, 25.0, p);  // crosses the rail, 32767 * 70 mdps = 2293.7 dps
  RampRate& rate = r.rate;
  const std::uint64_t t_on = r.bring_up({});  // 2000 dps, 833 Hz, FIFO
  rate.restart(t_on, p);
  r.clock.advance_ns(10 * p);
  port::GyroSample s[16] = {};
  port::ReadResult res{};
  ASSERT_EQ(r.driver.read_available(port::Span<port::GyroSample>(s), res), Status::ok);
  ASSERT_EQ(res.samples, 10u);
  EXPECT_FALSE(res.overflow);
  bool clipped = false;
  for (std::uint64_t n = 1; n <= 10; ++n) {
    EXPECT_EQ(s[n - 1].raw.x, expected_counts(rate.x_at(n), 70.0)) << "sample " << n;
    EXPECT_EQ(s[n - 1].raw.y, expected_counts(-0.5 * rate.x_at(n), 70.0));
    clipped = clipped || s[n - 1].raw.x == 32767;
  }
  EXPECT_TRUE(clipped) << "the ramp reached the rail";
  expect_accounted(r.chip);
}

TEST_P(Lsm6dsoDriver, OverflowReportedAsLostEqualsWhatTheModelDropped) {
  DriverRig r(GetParam());
  r.bring_up({port::Lsm6dsoFullScale::dps2000, port::Lsm6dsoOdr::hz6660, true});
  const std::uint64_t p = period_ns(10);
  static port::GyroSample s[kFifoWords];
  port::ReadResult res{};
  // Exactly full: FIFO_OVR_IA is set, but nothing was lost.
  r.clock.advance_ns(kFifoWords * p);
  ASSERT_EQ(r.driver.read_available(port::Span<port::GyroSample>(s), res), Status::ok);
  EXPECT_EQ(res.samples, kFifoWords);
  EXPECT_FALSE(res.overflow);
  EXPECT_EQ(res.lost, r.chip.samples_dropped());
  // One word over: one lost, and the driver says exactly that.
  r.clock.advance_ns((kFifoWords + 1) * p);
  ASSERT_EQ(r.driver.read_available(port::Span<port::GyroSample>(s), res), Status::data_loss);
  EXPECT_TRUE(res.overflow);
  EXPECT_EQ(r.chip.samples_dropped(), 1u);
  EXPECT_EQ(res.lost, 1u);
  EXPECT_EQ(res.samples, kFifoWords);
  // Many over: the chip does not count them, so the driver's 1 is a lower bound.
  r.clock.advance_ns((kFifoWords + 40) * p);
  ASSERT_EQ(r.driver.read_available(port::Span<port::GyroSample>(s), res), Status::data_loss);
  EXPECT_EQ(res.lost, 1u);
  EXPECT_EQ(r.chip.samples_dropped(), 41u);
  expect_accounted(r.chip);
}

INSTANTIATE_TEST_SUITE_P(Bus, Lsm6dsoDriver, ::testing::Values(Transport::spi, Transport::i2c),
                         [](const ::testing::TestParamInfo<Transport>& i) {
                           return i.param == Transport::spi ? "Spi" : "I2c";
                         });

}  // namespace
}  // namespace sora::sim::chip
