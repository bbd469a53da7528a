// SPDX-License-Identifier: MIT
// sora::sim_io's mocked-chip gyro path (sora/sim_io/chip_path.hpp): chip
// selection and bring-up errors, one sample per read at the chip's ODR, and
// a replay of generated motion with exact truth through every chip.
#include <cmath>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "sora/sim/accuracy.hpp"
#include "sora/sim/motion.hpp"
#include "sora/sim_io/chip_path.hpp"
#include "sora/sim_io/motion_source.hpp"
#include "sora/sim_io/replay.hpp"

namespace sora::sim_io {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(ChipPath, ParsesChipNamesLeniently) {
  ChipKind k = ChipKind::icm42688;
  EXPECT_TRUE(parse_chip_kind("LSM6DSO", k));
  EXPECT_EQ(k, ChipKind::lsm6dso);
  EXPECT_TRUE(parse_chip_kind("icm-42688-p", k));
  EXPECT_EQ(k, ChipKind::icm42688);
  EXPECT_TRUE(parse_chip_kind("MPU-6050", k));
  EXPECT_EQ(k, ChipKind::mpu6050);
  EXPECT_FALSE(parse_chip_kind("bmi270", k));
  EXPECT_FALSE(parse_chip_kind("", k));
}

TEST(ChipPath, RejectsARangeOrRateTheChipDoesNotHaveAndSaysWhatItHas) {
  ChipPathConfig c;
  c.chip = ChipKind::l3gd20h;
  c.full_scale_dps = 1000.0;
  std::unique_ptr<ChipGyroPath> p;
  std::string why;
  EXPECT_EQ(make_chip_path(c, p, why), Status::invalid_argument);
  EXPECT_FALSE(p);
  EXPECT_NE(why.find("245"), std::string::npos) << why;
  c.full_scale_dps = 2000.0;
  c.odr_hz = 1000.0;
  EXPECT_EQ(make_chip_path(c, p, why), Status::invalid_argument);
  EXPECT_NE(why.find("800"), std::string::npos) << why;
  c.odr_hz = 801.0;  // within 1% of a rate it has
  EXPECT_EQ(make_chip_path(c, p, why), Status::ok) << why;
  EXPECT_EQ(p->odr_hz(), 800.0);
}

TEST(ChipPath, Mpu6050HasNoSpi) {
  ChipPathConfig c;
  c.chip = ChipKind::mpu6050;
  c.bus = BusKind::spi;
  std::unique_ptr<ChipGyroPath> p;
  std::string why;
  EXPECT_EQ(make_chip_path(c, p, why), Status::invalid_argument);
  c.bus = BusKind::i2c;
  EXPECT_EQ(make_chip_path(c, p, why), Status::ok) << why;
}

TEST(ChipPath, EachReadIsOneChipSampleOfTheHeldRate) {
  for (BusKind bus : {BusKind::spi, BusKind::i2c}) {
    for (bool fifo : {true, false}) {
      ChipPathConfig c;
      c.bus = bus;
      c.use_fifo = fifo;
      std::unique_ptr<ChipGyroPath> p;
      std::string why;
      ASSERT_EQ(make_chip_path(c, p, why), Status::ok) << why;
      for (int k = 0; k < 50; ++k) {
        TraceSample s;
        s.t_s = k * 1e-3;
        // 100 * k / 16.4 deg/s: k * 100 counts exactly at 16.4 LSB/(deg/s).
        s.rate_rad_s = {k * 100 / 16.4 * kPi / 180.0, -k * 7 / 16.4 * kPi / 180.0, 0.0};
        GyroReading r;
        ASSERT_EQ(p->read(s, r), Status::ok) << k;
        EXPECT_EQ(r.counts[0], k * 100);
        EXPECT_EQ(r.counts[1], -k * 7);
        EXPECT_EQ(r.counts[2], 0);
      }
      EXPECT_EQ(p->stats().samples_read, 50u);
      EXPECT_EQ(p->stats().samples_lost, 0u);
    }
  }
}

TEST(ChipPath, ClippedAndNonFiniteRatesAreReported) {
  ChipPathConfig c;
  std::unique_ptr<ChipGyroPath> p;
  std::string why;
  ASSERT_EQ(make_chip_path(c, p, why), Status::ok) << why;
  TraceSample s;
  s.rate_rad_s = {3000.0 * kPi / 180.0, 0.0, 0.0};
  GyroReading r;
  EXPECT_EQ(p->read(s, r), Status::data_loss) << "beyond +-2000 deg/s";
  EXPECT_GE(r.counts[0], 32767 - 1);
  s.rate_rad_s = {std::nan(""), 0.0, 0.0};
  EXPECT_EQ(p->read(s, r), Status::invalid_argument);
}

// Generated motion with exact truth through every chip at its rate nearest
// 1 kHz: the lanes' numerical error stays within the accuracy claims.
TEST(ChipPath, GeneratedMotionThroughEveryChipMeetsTheNumericalTargets) {
  sim::Scenario scenario;
  ASSERT_EQ(make_varied_scenario(7, scenario), Status::ok);
  for (ChipKind chip : {ChipKind::icm42688, ChipKind::lsm6dso, ChipKind::bmi088, ChipKind::mpu6500,
                        ChipKind::mpu6050, ChipKind::l3gd20h}) {
    SCOPED_TRACE(to_string(chip));
    ChipPathConfig c;
    c.chip = chip;
    c.bus = chip == ChipKind::mpu6050 ? BusKind::i2c : BusKind::spi;
    std::unique_ptr<ChipGyroPath> p;
    std::string why;
    ASSERT_EQ(make_chip_path(c, p, why), Status::ok) << why;
    const double dt_s = 1.0 / p->odr_hz();
    MotionSource source(scenario, dt_s, static_cast<std::uint64_t>(20.0 / dt_s), "varied 20 s");
    ReplayConfig config;
    config.start_from_truth = true;
    ReplayReport r;
    ASSERT_EQ(run_replay(source, *p, config, r), Status::ok) << r.error.to_string();
    EXPECT_EQ(p->stats().samples_read, r.samples);
    EXPECT_LT(r.lane(IntegratorKind::fixed).vs_exact.max_rad(), sim::fixed_q30_target_rad);
    EXPECT_LT(r.lane(IntegratorKind::float32).vs_exact.max_rad(), sim::float32_target_rad);
  }
}

}  // namespace
}  // namespace sora::sim_io
