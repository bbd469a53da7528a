// SPDX-License-Identifier: MIT
// Contract tests for sora/fixed/fixed_math.hpp (integer/Q sqrt, atan2 to a
// binary angle).
//
// References are independent of the implementation: square roots are checked
// by their defining integer inequalities in 128-bit arithmetic (r^2 <= n <
// (r+1)^2 for floor; (2r-1)^2 < 4n < (2r+1)^2 for nearest), atan2 against
// double std::atan2 from <cmath>.
#include "sora/fixed/fixed_math.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <random>

#include "fixed_test_util.hpp"

namespace {

using sora::Q16_16;
using sora::Q1_15;
using sora::Q1_31;
using sora::Q2_30;
using sora::Status;
using sora_test::raw_str;
using sora_test::show;
using sora_test::uraw_str;
// 128-bit products for the exact sqrt inequalities (a GCC/Clang extension, test only).
__extension__ typedef unsigned __int128 u128;

constexpr std::int32_t kI32Max = std::numeric_limits<std::int32_t>::max();
constexpr std::int32_t kI32Min = std::numeric_limits<std::int32_t>::min();
constexpr std::uint64_t kU64Max = std::numeric_limits<std::uint64_t>::max();

// Random cases per property (fast enough for the sanitized twin).
constexpr int kRandomCases = 1 << 20;

// ------------------------------------------------------------ integer sqrt

bool is_floor_sqrt(u128 n, u128 r) {
  return r * r <= n && n < (r + 1) * (r + 1);
}
// r is the nearest integer to sqrt(n): |r - sqrt(n)| < 1/2  <=>  (2r-1)^2 < 4n < (2r+1)^2.
bool is_nearest_sqrt(u128 n, u128 r) {
  const u128 lo = r == 0 ? 0 : (2 * r - 1) * (2 * r - 1);
  return (r == 0 ? 4 * n < 1 : lo < 4 * n) && 4 * n < (2 * r + 1) * (2 * r + 1);
}

void check_isqrt32(std::uint32_t n) {
  const std::uint32_t f = sora::isqrt32(n);
  const std::uint32_t r = sora::isqrt32_rounded(n);
  ASSERT_TRUE(is_floor_sqrt(n, f)) << "isqrt32(" << uraw_str(n) << ") = " << f;
  ASSERT_TRUE(is_nearest_sqrt(n, r)) << "isqrt32_rounded(" << uraw_str(n) << ") = " << r;
}

void check_isqrt64(std::uint64_t n) {
  const std::uint32_t f = sora::isqrt64(n);
  const std::uint64_t r = sora::isqrt64_rounded(n);
  ASSERT_TRUE(is_floor_sqrt(n, f)) << "isqrt64(" << uraw_str(n, 64) << ") = " << f;
  ASSERT_TRUE(is_nearest_sqrt(n, r)) << "isqrt64_rounded(" << uraw_str(n, 64) << ") = " << r;
}

TEST(FixedMath, IsqrtEdgeValues) {
  static_assert(sora::isqrt32(0) == 0 && sora::isqrt32(1) == 1 && sora::isqrt32(15) == 3);
  static_assert(sora::isqrt64(kU64Max) == 0xFFFFFFFFu);
  EXPECT_EQ(sora::isqrt32(0), 0u);
  EXPECT_EQ(sora::isqrt32(3), 1u);
  EXPECT_EQ(sora::isqrt32(4), 2u);
  EXPECT_EQ(sora::isqrt32(0xFFFFFFFFu), 65535u);
  EXPECT_EQ(sora::isqrt32_rounded(2), 1u);                             // 1.414
  EXPECT_EQ(sora::isqrt32_rounded(3), 2u);                             // 1.732
  EXPECT_EQ(sora::isqrt32_rounded(6), 2u);                             // 2.449
  EXPECT_EQ(sora::isqrt32_rounded(7), 3u);                             // 2.646
  EXPECT_EQ(sora::isqrt32_rounded(0xFFFFFFFFu), 65536u);               // 65535.99999: needs 17 bits
  EXPECT_EQ(sora::isqrt32_rounded(65535u * 65535u + 65535u), 65535u);  // 65535.4999962
  EXPECT_EQ(sora::isqrt32_rounded(65535u * 65535u + 65536u), 65536u);  // 65535.5000038
  EXPECT_EQ(sora::isqrt64(kU64Max), 0xFFFFFFFFu);
  EXPECT_EQ(sora::isqrt64_rounded(kU64Max), std::uint64_t{1} << 32);
  EXPECT_EQ(sora::isqrt64(std::uint64_t{0xFFFFFFFF} * 0xFFFFFFFF), 0xFFFFFFFFu);
  EXPECT_EQ(sora::isqrt64(std::uint64_t{0xFFFFFFFF} * 0xFFFFFFFF - 1), 0xFFFFFFFEu);
  for (std::uint64_t n : {std::uint64_t{0}, std::uint64_t{1}, std::uint64_t{1} << 62,
                          (std::uint64_t{1} << 62) - 1, kU64Max, kU64Max - 1}) {
    check_isqrt64(n);
  }
}

// Every point where floor or nearest changes value: r^2 - 1, r^2, r^2 + r,
// r^2 + r + 1 for every 16-bit r, plus a dense stride sweep.
TEST(FixedMath, Isqrt32AtEveryTransition) {
  for (std::uint32_t r = 0; r <= 65535u; ++r) {
    const std::uint32_t sq = r * r;
    if (sq != 0) check_isqrt32(sq - 1);
    check_isqrt32(sq);
    check_isqrt32(sq + r);
    check_isqrt32(sq + r + 1);
  }
  for (std::uint64_t n = 0; n <= 0xFFFFFFFFu; n += 4093)
    check_isqrt32(static_cast<std::uint32_t>(n));
}

TEST(FixedMath, Isqrt64RandomAndNearSquares) {
  std::mt19937_64 rng(64);
  for (int i = 0; i < kRandomCases; ++i) {
    const std::uint64_t n = rng() >> (rng() % 64);  // every magnitude
    check_isqrt64(n);
    const std::uint64_t r = rng() >> 32;  // a 32-bit root
    const std::uint64_t sq = r * r;
    if (sq != 0) check_isqrt64(sq - 1);
    check_isqrt64(sq);
    check_isqrt64(sq + r);
    if (sq + r + 1 > sq) check_isqrt64(sq + r + 1);
  }
}

// --------------------------------------------------------------- Q sqrt

// root is the nearest Q to sqrt(x): for raw values, (2r-1)^2 < 4 * raw * 2^F < (2r+1)^2.
template <typename QT>
void check_q_sqrt(QT x) {
  QT root = QT::max();
  ASSERT_EQ(sora::sqrt(x, root), Status::ok) << show(x);
  ASSERT_GE(root.raw(), 0) << show(x);
  const u128 n = static_cast<u128>(static_cast<std::uint64_t>(x.raw())) << QT::frac_bits;
  ASSERT_TRUE(is_nearest_sqrt(n, static_cast<u128>(root.raw())))
      << "sqrt(" << show(x) << ") = " << show(root) << "; double says "
      << std::sqrt(static_cast<double>(x)) * std::ldexp(1.0, QT::frac_bits) << " raw";
}

TEST(FixedMath, QSqrtIsNearest) {
  for (std::int32_t r = 0; r <= 0x7FFF; ++r)
    check_q_sqrt(Q1_15::from_raw(static_cast<std::int16_t>(r)));
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<std::int32_t> dist(0, kI32Max);
  for (int i = 0; i < kRandomCases; ++i) {
    const std::int32_t r = dist(rng) >> (rng() % 31);  // r >= 0: every magnitude
    check_q_sqrt(Q1_31::from_raw(r));
    check_q_sqrt(Q2_30::from_raw(r));
    check_q_sqrt(Q16_16::from_raw(r));
  }
  for (std::int32_t r : {0, 1, 2, 3, kI32Max - 1, kI32Max}) {
    check_q_sqrt(Q1_31::from_raw(r));
    check_q_sqrt(Q2_30::from_raw(r));
    check_q_sqrt(Q16_16::from_raw(r));
  }
}

TEST(FixedMath, QSqrtExactValuesAndErrors) {
  Q2_30 root2;
  EXPECT_EQ(sora::sqrt(Q2_30(0.25), root2), Status::ok);
  EXPECT_Q_RAW(root2, 1 << 29);  // 0.5
  EXPECT_EQ(sora::sqrt(Q2_30(1.0), root2), Status::ok);
  EXPECT_Q_RAW(root2, 1 << 30);
  Q1_31 root1;
  EXPECT_EQ(sora::sqrt(Q1_31::max(), root1), Status::ok);
  EXPECT_Q_RAW(root1, kI32Max);  // sqrt(1 - 2^-31) = 1 - 2^-32 - ...: rounds to max, no overflow
  EXPECT_EQ(sora::sqrt(Q1_31(), root1), Status::ok);
  EXPECT_Q_RAW(root1, 0);
  Q16_16 root16;
  EXPECT_EQ(sora::sqrt(Q16_16(16), root16), Status::ok);
  EXPECT_Q_RAW(root16, 4 * 65536);
  Q1_15 root15;
  EXPECT_EQ(sora::sqrt(Q1_15::max(), root15), Status::ok);
  EXPECT_Q_RAW(root15, 0x7FFF);
  // Negative input: invalid_argument, and the root is set to 0.
  root1 = Q1_31::max();
  EXPECT_EQ(sora::sqrt(Q1_31::from_raw(-1), root1), Status::invalid_argument);
  EXPECT_Q_RAW(root1, 0);
  root1 = Q1_31::max();
  EXPECT_EQ(sora::sqrt(Q1_31::min(), root1), Status::invalid_argument);
  EXPECT_Q_RAW(root1, 0);
  root15 = Q1_15::max();
  EXPECT_EQ(sora::sqrt(Q1_15::min(), root15), Status::invalid_argument);
  EXPECT_Q_RAW(root15, 0);
}

// ----------------------------------------------------------------- atan2

// Max |error| of atan2_bam32 in LSB of a 32-bit binary angle (2 pi / 2^32 =
// 1.46e-9 rad). Budget: 32 CORDIC steps leave at most atan(2^-31) =
// 0.318 LSB, the final rounding adds 0.5 LSB, the angle table and the
// 64-bit datapath < 0.001 LSB: 0.819. Measured 0.818 on these sweeps.
constexpr double kAtan2MaxErrLsb = 0.82;
// The RMS of the same sweeps (measured 0.297): a regression guard.
constexpr double kAtan2MaxRmsLsb = 0.30;
// CORDIC table: each side (constexpr atan in the core, std::atan here) is
// within ~2 ulp of atan(2^-i)/(2 pi); entries are < 2^53, where one ulp is
// at most 1 unit (2^-56 turn), so two correct generations differ by <= 4.
constexpr double kCordicTableTolUnits = 4.0;

struct Atan2Stats {
  double max_lsb = 0.0;
  double sum_sq = 0.0;
  std::uint64_t count = 0;
  std::int32_t worst_y = 0;
  std::int32_t worst_x = 0;
  std::uint32_t worst_result = 0;

  void add(std::int32_t y, std::int32_t x) {
    const std::uint32_t a = sora::atan2_bam32(y, x);
    const double ref = std::atan2(static_cast<double>(y), static_cast<double>(x)) /
                       (2.0 * std::acos(-1.0)) * 0x1p32;  // in (-2^31, 2^31]
    double err = static_cast<double>(a) - ref;            // compare mod 2^32
    err -= 0x1p32 * std::round(err / 0x1p32);
    err = std::fabs(err);
    sum_sq += err * err;
    ++count;
    if (err > max_lsb) {
      max_lsb = err;
      worst_y = y;
      worst_x = x;
      worst_result = a;
    }
  }
  std::string describe() const {
    return "max " + std::to_string(max_lsb) + " LSB, rms " + std::to_string(rms()) + " LSB over " +
           std::to_string(count) + " inputs; worst at y = " + raw_str(worst_y) +
           ", x = " + raw_str(worst_x) + " -> " + uraw_str(worst_result);
  }
  double rms() const { return count == 0 ? 0.0 : std::sqrt(sum_sq / static_cast<double>(count)); }
};

std::int32_t to_i32_clamped(double v) {
  if (v >= 2147483647.0) return kI32Max;
  if (v <= -2147483648.0) return kI32Min;
  return static_cast<std::int32_t>(std::lround(v));
}

TEST(FixedMath, CordicTableMatchesIndependentRegeneration) {
  for (int i = 0; i < sora::detail::kCordicSteps; ++i) {
    const double want = std::atan(std::ldexp(1.0, -i)) / (2.0 * std::acos(-1.0)) * 0x1p56;
    const auto have = sora::detail::kCordicAtan.entry[i];
    EXPECT_LE(std::fabs(static_cast<double>(have) - want), kCordicTableTolUnits)
        << "entry " << i << ": " << uraw_str(have, 64) << " vs <cmath> " << want;
  }
}

// Exact results where the true angle is a multiple of 45 degrees: with an
// error below 1 LSB the result must be that multiple exactly.
TEST(FixedMath, Atan2AxesDiagonalsAndZero) {
  static_assert(sora::atan2_bam32(0, 0) == 0);
  static_assert(sora::atan2_bam32(1, 0) == 1u << 30);
  constexpr std::uint32_t k45 = std::uint32_t{1} << 29;
  struct Case {
    std::int32_t y, x;
    std::uint32_t want;
  };
  const Case cases[] = {
      {0, 0, 0},
      {0, 1, 0},
      {0, kI32Max, 0},
      {1, 0, 2 * k45},
      {kI32Max, 0, 2 * k45},
      {0, -1, 4 * k45},
      {0, kI32Min, 4 * k45},
      {-1, 0, 6 * k45},
      {kI32Min, 0, 6 * k45},
      {1, 1, k45},
      {1, -1, 3 * k45},
      {-1, -1, 5 * k45},
      {-1, 1, 7 * k45},
      {12345, 12345, k45},
      {kI32Max, kI32Max, k45},
      {kI32Min, kI32Min, 5 * k45},
      {kI32Max, -kI32Max, 3 * k45},
      {-kI32Max, kI32Max, 7 * k45},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(sora::atan2_bam32(c.y, c.x), c.want)
        << "atan2(" << raw_str(c.y) << ", " << raw_str(c.x)
        << ") = " << uraw_str(sora::atan2_bam32(c.y, c.x)) << ", want " << uraw_str(c.want);
  }
  // INT32_MIN against everything else: within the bound.
  Atan2Stats s;
  for (std::int32_t v : {kI32Min, kI32Min + 1, -1, 0, 1, kI32Max}) {
    s.add(kI32Min, v);
    s.add(v, kI32Min);
  }
  EXPECT_LE(s.max_lsb, kAtan2MaxErrLsb) << s.describe();
}

// Dense sweep: points on circles of very different radii (the result must
// not depend on scale), every small integer vector, and random pairs.
TEST(FixedMath, Atan2ErrorBoundOnDenseSweep) {
  Atan2Stats s;
  constexpr int kAnglesPerCircle = 1 << 20;
  const double two_pi = 2.0 * std::acos(-1.0);
  for (double radius : {2147483647.0, 1048576.0, 1000.0}) {
    for (int k = 0; k < kAnglesPerCircle; ++k) {
      const double t = two_pi * k / kAnglesPerCircle;
      s.add(to_i32_clamped(radius * std::sin(t)), to_i32_clamped(radius * std::cos(t)));
    }
  }
  for (std::int32_t y = -64; y <= 64; ++y) {
    for (std::int32_t x = -64; x <= 64; ++x) s.add(y, x);
  }
  std::mt19937_64 rng(2);
  std::uniform_int_distribution<std::int32_t> dist(kI32Min, kI32Max);
  for (int i = 0; i < kRandomCases; ++i) s.add(dist(rng), dist(rng));
  EXPECT_LE(s.max_lsb, kAtan2MaxErrLsb) << s.describe();
  EXPECT_LE(s.rms(), kAtan2MaxRmsLsb) << s.describe();
}

// Reflections are exact by construction (the octant reduction is integer),
// everywhere except the origin.
TEST(FixedMath, Atan2ReflectionsAreExact) {
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<std::int32_t> dist(kI32Min + 1, kI32Max);
  for (int i = 0; i < kRandomCases / 4; ++i) {
    // Every magnitude (division, not >>, to stay clear of negative shifts).
    const std::int32_t y = dist(rng) / (std::int32_t{1} << (rng() % 31));
    const std::int32_t x = dist(rng) / (std::int32_t{1} << (rng() % 31));
    if (x == 0 && y == 0) continue;  // atan2(0, 0) = 0 by convention, reflected or not
    const std::uint32_t a = sora::atan2_bam32(y, x);
    ASSERT_EQ(sora::atan2_bam32(-y, x), 0u - a) << raw_str(y) << ", " << raw_str(x);
    ASSERT_EQ(sora::atan2_bam32(y, -x), (1u << 31) - a) << raw_str(y) << ", " << raw_str(x);
    ASSERT_EQ(sora::atan2_bam32(x, y), (1u << 30) - a) << raw_str(y) << ", " << raw_str(x);
    // Scale invariance for exact scalings (powers of two that do not overflow).
    if (std::abs(y) < (1 << 20) && std::abs(x) < (1 << 20)) {
      ASSERT_EQ(sora::atan2_bam32(y * 1024, x * 1024), a) << raw_str(y) << ", " << raw_str(x);
    }
  }
}

TEST(FixedMath, Atan2OfQValues) {
  EXPECT_EQ(sora::atan2_bam32(Q1_15(0.5), Q1_15(0.5)), 1u << 29);
  EXPECT_EQ(sora::atan2_bam32(Q1_31(-0.5), Q1_31(0.0)), 3u << 30);
  EXPECT_EQ(sora::atan2_bam32(Q1_31::min(), Q1_31::min()), 5u << 29);
}

}  // namespace
