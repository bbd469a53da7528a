// SPDX-License-Identifier: MIT
// Contracts of the quantised gyro model (sora/sim/quantize.hpp).
#include <cmath>
#include <cstdint>
#include <limits>

#include <gtest/gtest.h>

#include "sora/sim/quantize.hpp"

namespace {

using sora::Status;
using sora::Vec3;
using sora::sim::GyroQuantizer;
using sora::sim::RawCounts;
using sora::sim::round_to_counts;

// pi from the C library, independent of sora::Constants.
const double kPi = std::acos(-1.0);

struct RoundCase {
  double value_lsb;
  std::int16_t counts;
  Status status;
};

void expect_rounds(const RoundCase& c) {
  std::int16_t out = 12345;
  const Status s = round_to_counts(c.value_lsb, out);
  EXPECT_EQ(out, c.counts) << "value " << c.value_lsb << " (hex float " << std::hexfloat
                           << c.value_lsb << std::defaultfloat << ")";
  EXPECT_EQ(s, c.status) << "value " << c.value_lsb << ": " << sora::to_string(s);
}

TEST(RoundToCounts, NearestWithTiesAwayFromZero) {
  const double below_half = std::nextafter(0.5, 0.0);  // 0.49999999999999994
  const RoundCase cases[] = {
      {0.0, 0, Status::ok},
      {-0.0, 0, Status::ok},
      {below_half, 0, Status::ok},  // where "x + 0.5 then truncate" gives 1
      {-below_half, 0, Status::ok},
      {0.5, 1, Status::ok},
      {-0.5, -1, Status::ok},
      {1.5, 2, Status::ok},
      {-1.5, -2, Status::ok},
      {2.5, 3, Status::ok},  // away from zero, not to even
      {-2.5, -3, Status::ok},
      {16.4, 16, Status::ok},
      {-16.6, -17, Status::ok},
      {1000.49, 1000, Status::ok},
      {std::nextafter(1000.5, 0.0), 1000, Status::ok},
  };
  for (const RoundCase& c : cases) expect_rounds(c);
}

TEST(RoundToCounts, SaturatesAtTheInt16EndsAndReportsClipping) {
  const double inf = std::numeric_limits<double>::infinity();
  const RoundCase cases[] = {
      {32767.0, 32767, Status::ok},
      {32767.4, 32767, Status::ok},
      {std::nextafter(32767.5, 0.0), 32767, Status::ok},
      {32767.5, 32767, Status::data_loss},  // the tie rounds to 32768: out of range
      {32768.0, 32767, Status::data_loss},
      {1e300, 32767, Status::data_loss},
      {inf, 32767, Status::data_loss},
      {-32767.0, -32767, Status::ok},
      {-32768.0, -32768, Status::ok},
      {std::nextafter(-32768.5, 0.0), -32768, Status::ok},
      {-32768.5, -32768, Status::data_loss},  // the tie rounds to -32769
      {-32769.0, -32768, Status::data_loss},
      {-inf, -32768, Status::data_loss},
  };
  for (const RoundCase& c : cases) expect_rounds(c);
}

TEST(RoundToCounts, NanIsInvalidAndReadsZero) {
  expect_rounds({std::numeric_limits<double>::quiet_NaN(), 0, Status::invalid_argument});
}

TEST(GyroQuantizer, ScaleIsTheDatasheetSensitivity) {
  const GyroQuantizer gyro;  // default: 16.4 LSB/(deg/s)
  // Independent of the header's arithmetic: 16.4 LSB per deg/s, 180/pi deg per rad.
  const double lsb_per_rad_s = 16.4 * 180.0 / kPi;
  // A product and a quotient of correctly rounded values: within 4 ulps.
  constexpr double kScaleRelTol = 4.0 * std::numeric_limits<double>::epsilon();
  EXPECT_NEAR(gyro.lsb_per_rad_s(), lsb_per_rad_s, kScaleRelTol * lsb_per_rad_s);
  EXPECT_NEAR(gyro.rad_s_per_lsb(), 1.0 / lsb_per_rad_s, kScaleRelTol / lsb_per_rad_s);

  const double dps = kPi / 180.0;
  RawCounts c{};
  EXPECT_EQ(gyro.quantize({1.0 * dps, -1.0 * dps, 10.0 * dps}, c), Status::ok);
  EXPECT_EQ(c, (RawCounts{16, -16, 164}));  // 16.4 -> 16, 164 exactly
  // Full scale: 32767 / 16.4 = 1997.99 deg/s still fits, 1998.1 deg/s clips.
  EXPECT_EQ(gyro.quantize({1997.9 * dps, -1997.9 * dps, 0.0}, c), Status::ok);
  EXPECT_EQ(c, (RawCounts{32766, -32766, 0}));  // 32765.56 -> 32766
  EXPECT_EQ(gyro.quantize({1998.1 * dps, 0.0, 0.0}, c), Status::data_loss);
  EXPECT_EQ(c, (RawCounts{32767, 0, 0}));
  EXPECT_EQ(gyro.quantize({0.0, -2000.0 * dps, 0.0}, c), Status::data_loss);
  EXPECT_EQ(c, (RawCounts{0, -32768, 0}));
  EXPECT_NEAR(gyro.max_unclipped_rate_rad_s() / dps, 32767.5 / 16.4, 1e-9);
}

TEST(GyroQuantizer, EveryCountSurvivesTheRoundTrip) {
  const GyroQuantizer gyro;
  for (std::int32_t v = -32768; v <= 32767; ++v) {
    const auto c = static_cast<std::int16_t>(v);
    const RawCounts counts{c, static_cast<std::int16_t>(-(v + 1)), c};
    const Vec3<double> rate = gyro.rate_rad_s<double>(counts);
    RawCounts back{};
    ASSERT_EQ(gyro.quantize(rate, back), Status::ok) << "count " << v;
    ASSERT_EQ(back, counts) << "count " << v;
  }
}

TEST(GyroQuantizer, DequantisesInTheRequestedType) {
  const GyroQuantizer gyro;
  const RawCounts counts{-32768, 1, 32767};
  const Vec3<float> f = gyro.rate_rad_s<float>(counts);
  const auto scale_f = static_cast<float>(gyro.rad_s_per_lsb());
  EXPECT_EQ(f.x, -32768.0f * scale_f);
  EXPECT_EQ(f.y, scale_f);
  EXPECT_EQ(f.z, 32767.0f * scale_f);
  const Vec3<double> d = gyro.rate_rad_s<double>(counts);
  EXPECT_EQ(d.x, -32768.0 * gyro.rad_s_per_lsb());
  EXPECT_EQ(d.z, 32767.0 * gyro.rad_s_per_lsb());
}

TEST(GyroQuantizer, WritesEveryAxisAndRanksNanAboveClipping) {
  const GyroQuantizer gyro;
  RawCounts c{7, 7, 7};
  EXPECT_EQ(gyro.quantize({std::numeric_limits<double>::quiet_NaN(), 100.0, 0.001}, c),
            Status::invalid_argument);
  EXPECT_EQ(c, (RawCounts{0, 32767, 1}));  // 0.001 rad/s = 0.94 LSB -> 1
}

TEST(GyroQuantizer, InvalidSensitivityIsAFailedPrecondition) {
  for (const double sensitivity : {0.0, -16.4, std::numeric_limits<double>::quiet_NaN()}) {
    const GyroQuantizer gyro(sensitivity);
    RawCounts c{7, 7, 7};
    EXPECT_EQ(gyro.quantize({0.0, 0.0, 0.0}, c), Status::failed_precondition) << sensitivity;
    EXPECT_EQ(c, (RawCounts{0, 0, 0}));
  }
}

}  // namespace
