// SPDX-License-Identifier: MIT
// Contract tests for sora/fixed/q.hpp.
//
// References are computed independently of the implementation: conversions
// against std::ldexp + std::llround (C's round-half-away-from-zero) in double,
// products against integer division / remainder of the exact product (the
// implementation uses shifts), all clamped to the storage range by hand.
#include "sora/fixed/q.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <type_traits>

#include "fixed_test_util.hpp"

namespace {

using sora::Q;
using sora::Q16_16;
using sora::Q1_15;
using sora::Q1_31;
using sora::Q2_14;
using sora::Q2_30;
using sora::Q4_28;
using sora_test::show;

constexpr std::int32_t kI32Max = std::numeric_limits<std::int32_t>::max();
constexpr std::int32_t kI32Min = std::numeric_limits<std::int32_t>::min();
constexpr std::int16_t kI16Max = std::numeric_limits<std::int16_t>::max();
constexpr std::int16_t kI16Min = std::numeric_limits<std::int16_t>::min();

// Number of random cases per property: enough to hit every sign combination
// and magnitude many times, small enough for the sanitized build.
constexpr int kRandomCases = 200000;

template <typename QT>
std::int64_t clamp_to_storage(std::int64_t v) {
  using S = typename QT::storage_type;
  if (v > std::numeric_limits<S>::max()) return std::numeric_limits<S>::max();
  if (v < std::numeric_limits<S>::min()) return std::numeric_limits<S>::min();
  return v;
}

// Reference double -> Q: NaN -> 0, else llround(x * 2^F) clamped. llround is
// only called on values it can represent.
template <typename QT>
std::int64_t ref_from_double(double x) {
  if (std::isnan(x)) return 0;
  const double v = std::ldexp(x, QT::frac_bits);
  if (v >= 0x1p62) return std::numeric_limits<typename QT::storage_type>::max();
  if (v <= -0x1p62) return std::numeric_limits<typename QT::storage_type>::min();
  return clamp_to_storage<QT>(std::llround(v));
}

// Reference round-half-away-from-zero of p / 2^s using C++ integer division
// (which truncates toward zero) and the remainder.
std::int64_t ref_div_round(std::int64_t p, int s) {
  if (s == 0) return p;
  const std::int64_t d = std::int64_t{1} << s;
  std::int64_t q = p / d;
  const std::int64_t r = p % d;
  if (2 * (r < 0 ? -r : r) >= d) q += (p < 0 ? -1 : 1);
  return q;
}

// ---------------------------------------------------------------- formats

TEST(FixedQ, FormatTraits) {
  static_assert(sizeof(Q1_31) == 4 && sizeof(Q2_30) == 4 && sizeof(Q16_16) == 4);
  static_assert(sizeof(Q1_15) == 2 && sizeof(Q2_14) == 2);
  static_assert(std::is_trivially_copyable_v<Q1_31> && std::is_standard_layout_v<Q1_31>);
  static_assert(Q1_31::frac_bits == 31 && Q1_31::int_bits == 1);
  static_assert(Q2_30::frac_bits == 30 && Q2_30::int_bits == 2);
  static_assert(Q4_28::int_bits == 4 && Q16_16::int_bits == 16);
  static_assert(Q1_15::frac_bits == 15 && Q1_15::int_bits == 1 && Q2_14::int_bits == 2);
  static_assert(std::is_same_v<Q1_15::wide_type, std::int32_t>);
  static_assert(std::is_same_v<Q1_31::wide_type, std::int64_t>);
  // Explicit conversions only.
  static_assert(!std::is_convertible_v<double, Q1_31>);
  static_assert(!std::is_convertible_v<int, Q16_16>);
  static_assert(!std::is_convertible_v<Q16_16, double>);
  static_assert(std::is_constructible_v<Q16_16, double>);
  static_assert(!std::is_constructible_v<Q16_16, bool>);
  // Usable at compile time.
  static_assert(Q1_31(0.5).raw() == 0x40000000);
  static_assert((Q16_16(3) * Q16_16(-2.5)).raw() == -7 * 65536 - 32768);
  static_assert(Q1_31::from_raw(kI32Min) * Q1_31::from_raw(kI32Min) == Q1_31::max());
  SUCCEED();
}

TEST(FixedQ, RawRoundTripAndLimits) {
  for (std::int32_t r : {kI32Min, kI32Min + 1, -1, 0, 1, kI32Max - 1, kI32Max}) {
    EXPECT_Q_RAW(Q1_31::from_raw(r), r);
  }
  EXPECT_Q_RAW(Q1_31::max(), kI32Max);
  EXPECT_Q_RAW(Q1_31::min(), kI32Min);
  EXPECT_Q_RAW(Q1_31::lsb(), 1);
  EXPECT_Q_RAW(Q1_15::max(), kI16Max);
  EXPECT_Q_RAW(Q1_15::min(), kI16Min);
  EXPECT_Q_RAW(Q1_31(), 0);
}

// ------------------------------------------------------- from floating point

TEST(FixedQ, FromDoubleExactValues) {
  EXPECT_Q_RAW(Q1_31(0.0), 0);
  EXPECT_Q_RAW(Q1_31(-0.0), 0);
  EXPECT_Q_RAW(Q1_31(0.5), 0x40000000);
  EXPECT_Q_RAW(Q1_31(-0.5), -0x40000000);
  EXPECT_Q_RAW(Q1_31(-1.0), kI32Min);  // -1 is representable
  EXPECT_Q_RAW(Q2_30(1.0), 0x40000000);
  EXPECT_Q_RAW(Q2_30(-2.0), kI32Min);
  EXPECT_Q_RAW(Q16_16(1.5), 0x18000);
  EXPECT_Q_RAW(Q16_16(-32768.0), kI32Min);
  EXPECT_Q_RAW(Q1_15(-1.0), kI16Min);
  EXPECT_Q_RAW(Q1_15(0.25), 0x2000);
}

// Ties at half an LSB round away from zero (2.5 LSB -> 3, not 2 as ties-to-even would).
TEST(FixedQ, FromDoubleRoundsTiesAwayFromZero) {
  const double lsb = std::ldexp(1.0, -16);
  EXPECT_Q_RAW(Q16_16(0.5 * lsb), 1);
  EXPECT_Q_RAW(Q16_16(-0.5 * lsb), -1);
  EXPECT_Q_RAW(Q16_16(1.5 * lsb), 2);
  EXPECT_Q_RAW(Q16_16(2.5 * lsb), 3);
  EXPECT_Q_RAW(Q16_16(-2.5 * lsb), -3);
  EXPECT_Q_RAW(Q16_16(std::nextafter(0.5 * lsb, 0.0)), 0);
  EXPECT_Q_RAW(Q16_16(std::nextafter(-0.5 * lsb, 0.0)), 0);
  // The classic "x + 0.5 then truncate" bug: 0.49999999999999994 + 0.5 == 1.0 in double.
  EXPECT_Q_RAW((Q<std::int32_t, 0>(0.49999999999999994)), 0);
  EXPECT_Q_RAW((Q<std::int32_t, 0>(-0.49999999999999994)), 0);
  EXPECT_Q_RAW(Q1_15(std::ldexp(1.0, -16)), 1);
  EXPECT_Q_RAW(Q1_15(-std::ldexp(1.0, -16)), -1);
}

TEST(FixedQ, FromDoubleSaturatesAndMapsNanToZero) {
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_Q_RAW(Q1_31(1.0), kI32Max);                         // +1 is not representable in Q1.31
  EXPECT_Q_RAW(Q1_31(1.0 - std::ldexp(1.0, -32)), kI32Max);  // max + 1/2 LSB rounds up to the rail
  EXPECT_Q_RAW(Q1_31(1.0 - std::ldexp(1.0, -31)), kI32Max);  // exactly max
  EXPECT_Q_RAW(Q1_31(-1.0 - std::ldexp(1.0, -32)), kI32Min);
  EXPECT_Q_RAW(Q1_31(-1.0 - std::ldexp(1.0, -33)), kI32Min);
  EXPECT_Q_RAW(Q1_31(1e300), kI32Max);
  EXPECT_Q_RAW(Q1_31(-1e300), kI32Min);
  EXPECT_Q_RAW(Q1_31(inf), kI32Max);
  EXPECT_Q_RAW(Q1_31(-inf), kI32Min);
  EXPECT_Q_RAW(Q1_31(nan), 0);
  EXPECT_Q_RAW(Q1_15(inf), kI16Max);
  EXPECT_Q_RAW(Q1_15(-inf), kI16Min);
  EXPECT_Q_RAW(Q1_15(nan), 0);
  EXPECT_Q_RAW(Q16_16(40000.0), kI32Max);
  EXPECT_Q_RAW(Q16_16(std::numeric_limits<float>::quiet_NaN()), 0);
  EXPECT_Q_RAW(Q16_16(std::numeric_limits<float>::infinity()), kI32Max);
}

template <typename QT>
void check_random_doubles(std::mt19937_64& rng) {
  // Uniform over a range a little wider than the format, so both rails and
  // every magnitude are exercised.
  const double hi = std::ldexp(1.0, QT::int_bits - 1) * 1.25;
  std::uniform_real_distribution<double> dist(-hi, hi);
  for (int i = 0; i < kRandomCases; ++i) {
    const double x = dist(rng);
    const QT q(x);
    ASSERT_EQ(q.raw(), ref_from_double<QT>(x)) << "x = " << x << ", got " << show(q);
    // A double that is exactly a raw value converts back and forth exactly.
    ASSERT_EQ(static_cast<double>(QT::from_raw(q.raw())),
              std::ldexp(double(q.raw()), -QT::frac_bits));
  }
}

TEST(FixedQ, FromDoubleMatchesReferenceOnRandomValues) {
  std::mt19937_64 rng(12345);
  check_random_doubles<Q1_31>(rng);
  check_random_doubles<Q2_30>(rng);
  check_random_doubles<Q16_16>(rng);
  check_random_doubles<Q1_15>(rng);
  check_random_doubles<Q2_14>(rng);
}

// float -> Q must equal double(float) -> Q (float widens to double exactly).
TEST(FixedQ, FromFloatMatchesFromDouble) {
  std::mt19937_64 rng(777);
  std::uniform_real_distribution<float> dist(-1.3f, 1.3f);
  for (int i = 0; i < kRandomCases; ++i) {
    const float x = dist(rng);
    ASSERT_EQ(Q1_31(x).raw(), Q1_31(double(x)).raw()) << "x = " << x;
    ASSERT_EQ(Q1_15(x).raw(), Q1_15(double(x)).raw()) << "x = " << x;
    ASSERT_EQ(Q16_16(x * 30000.0f).raw(), Q16_16(double(x * 30000.0f)).raw()) << "x = " << x;
  }
  // Just below 1: the largest float below 1 is 1 - 2^-24, exactly representable.
  EXPECT_Q_RAW(Q1_31(std::nextafter(1.0f, 0.0f)), kI32Max - 127);
  EXPECT_Q_RAW(Q1_31(1.0f), kI32Max);
  EXPECT_Q_RAW(Q1_31(-1.0f), kI32Min);
}

// ------------------------------------------------------- to floating / int

TEST(FixedQ, ToDoubleIsExact) {
  EXPECT_EQ(static_cast<double>(Q1_31::min()), -1.0);
  EXPECT_EQ(static_cast<double>(Q1_31::max()), 1.0 - std::ldexp(1.0, -31));
  EXPECT_EQ(static_cast<double>(Q1_31::lsb()), std::ldexp(1.0, -31));
  EXPECT_EQ(static_cast<double>(Q16_16::min()), -32768.0);
  EXPECT_EQ(static_cast<double>(Q1_15::max()), 1.0 - std::ldexp(1.0, -15));
  EXPECT_EQ(static_cast<float>(Q1_15::min()), -1.0f);
  EXPECT_EQ(static_cast<float>(Q2_30(1.0)), 1.0f);
}

TEST(FixedQ, FromIntegerIsExactOrSaturates) {
  EXPECT_Q_RAW(Q16_16(3), 3 * 65536);
  EXPECT_Q_RAW(Q16_16(-3), -3 * 65536);
  EXPECT_Q_RAW(Q16_16(32767), 32767 * 65536);
  EXPECT_Q_RAW(Q16_16(-32768), kI32Min);
  EXPECT_Q_RAW(Q16_16(32768), kI32Max);
  EXPECT_Q_RAW(Q16_16(-32769), kI32Min);
  EXPECT_Q_RAW(Q16_16(40000u), kI32Max);
  EXPECT_Q_RAW(Q16_16(std::numeric_limits<std::int64_t>::min()), kI32Min);
  EXPECT_Q_RAW(Q16_16(std::numeric_limits<std::uint64_t>::max()), kI32Max);
  EXPECT_Q_RAW(Q1_31(0), 0);
  EXPECT_Q_RAW(Q1_31(-1), kI32Min);
  EXPECT_Q_RAW(Q1_31(1), kI32Max);
  EXPECT_Q_RAW(Q2_30(1), 0x40000000);
  EXPECT_Q_RAW(Q2_30(2), kI32Max);
  EXPECT_Q_RAW(Q2_30(-2), kI32Min);
  EXPECT_Q_RAW(Q1_15(-1), kI16Min);
  EXPECT_Q_RAW(Q1_15(1), kI16Max);
  EXPECT_Q_RAW((Q<std::int32_t, 0>(kI32Min)), kI32Min);
}

TEST(FixedQ, ToIntRoundsTiesAwayFromZero) {
  EXPECT_EQ(Q16_16(2.5).to_int(), 3);
  EXPECT_EQ(Q16_16(-2.5).to_int(), -3);
  EXPECT_EQ(Q16_16(3.5).to_int(), 4);
  EXPECT_EQ(Q16_16(2.5 - std::ldexp(1.0, -16)).to_int(), 2);
  EXPECT_EQ(Q16_16(-2.5 + std::ldexp(1.0, -16)).to_int(), -2);
  EXPECT_EQ(Q16_16::max().to_int(), 32768);  // 32768 - 2^-16 rounds up; fits int32
  EXPECT_EQ(Q16_16::min().to_int(), -32768);
  EXPECT_EQ(Q1_31::max().to_int(), 1);
  EXPECT_EQ(Q1_31::min().to_int(), -1);
  EXPECT_EQ(Q1_31(0.5).to_int(), 1);
  EXPECT_EQ(Q1_31(-0.5).to_int(), -1);
  EXPECT_EQ(Q1_31::from_raw(0x3FFFFFFF).to_int(), 0);
  EXPECT_EQ(Q1_15(-0.5).to_int(), -1);
  EXPECT_EQ((Q<std::int32_t, 0>::min().to_int()), kI32Min);
}

// ---------------------------------------------------------- add, sub, neg

template <typename QT>
void check_random_add_sub(std::mt19937_64& rng) {
  using S = typename QT::storage_type;
  std::uniform_int_distribution<std::int64_t> dist(std::numeric_limits<S>::min(),
                                                   std::numeric_limits<S>::max());
  for (int i = 0; i < kRandomCases; ++i) {
    const auto a = QT::from_raw(static_cast<S>(dist(rng)));
    const auto b = QT::from_raw(static_cast<S>(dist(rng)));
    const std::int64_t sum = clamp_to_storage<QT>(std::int64_t{a.raw()} + b.raw());
    const std::int64_t diff = clamp_to_storage<QT>(std::int64_t{a.raw()} - b.raw());
    ASSERT_EQ((a + b).raw(), sum) << show(a) << " + " << show(b) << " = " << show(a + b);
    ASSERT_EQ((a - b).raw(), diff) << show(a) << " - " << show(b) << " = " << show(a - b);
  }
}

TEST(FixedQ, AddSubMatchReferenceAndSaturate) {
  std::mt19937_64 rng(99);
  check_random_add_sub<Q1_31>(rng);
  check_random_add_sub<Q1_15>(rng);
  EXPECT_Q_RAW(Q1_31::max() + Q1_31::lsb(), kI32Max);
  EXPECT_Q_RAW(Q1_31::max() + Q1_31::max(), kI32Max);
  EXPECT_Q_RAW(Q1_31::min() - Q1_31::lsb(), kI32Min);
  EXPECT_Q_RAW(Q1_31::min() + Q1_31::min(), kI32Min);
  EXPECT_Q_RAW(Q1_31::min() - Q1_31::max(), kI32Min);
  EXPECT_Q_RAW(Q1_31::max() - Q1_31::min(), kI32Max);
  EXPECT_Q_RAW(Q1_31::min() + Q1_31::max(), -1);
  EXPECT_Q_RAW(Q1_15::max() + Q1_15::lsb(), kI16Max);
  EXPECT_Q_RAW(Q1_15::min() - Q1_15::lsb(), kI16Min);
  Q16_16 acc(32000);
  acc += Q16_16(1000);
  EXPECT_Q_RAW(acc, kI32Max);
  acc -= Q16_16::max();
  EXPECT_Q_RAW(acc, 0);
}

TEST(FixedQ, NegationAndAbsSaturateAtMin) {
  EXPECT_Q_RAW(-Q1_31::min(), kI32Max);  // -(-1) = +1 is not representable: rail
  EXPECT_Q_RAW(-Q1_31::max(), kI32Min + 1);
  EXPECT_Q_RAW(-Q1_31(), 0);
  EXPECT_Q_RAW(-Q1_31::lsb(), -1);
  EXPECT_Q_RAW(-Q1_15::min(), kI16Max);
  EXPECT_Q_RAW(sora::abs(Q1_31::min()), kI32Max);
  EXPECT_Q_RAW(sora::abs(Q1_31::from_raw(-5)), 5);
  EXPECT_Q_RAW(sora::abs(Q1_15::min()), kI16Max);
  EXPECT_Q_RAW(sora::abs(Q1_15::from_raw(7)), 7);
}

TEST(FixedQ, Comparisons) {
  EXPECT_TRUE(Q1_31::min() < Q1_31::max());
  EXPECT_TRUE(Q1_31::min() <= Q1_31::min());
  EXPECT_TRUE(Q1_31::max() > Q1_31());
  EXPECT_TRUE(Q1_31::max() >= Q1_31::max());
  EXPECT_TRUE(Q1_31(0.25) == Q1_31::from_raw(1 << 29));
  EXPECT_TRUE(Q1_31(0.25) != Q1_31(-0.25));
}

// ------------------------------------------------------------- multiply

template <typename QT>
void check_random_products(std::mt19937_64& rng) {
  using S = typename QT::storage_type;
  std::uniform_int_distribution<std::int64_t> dist(std::numeric_limits<S>::min(),
                                                   std::numeric_limits<S>::max());
  for (int i = 0; i < kRandomCases; ++i) {
    const auto a = QT::from_raw(static_cast<S>(dist(rng)));
    const auto b = QT::from_raw(static_cast<S>(dist(rng)));
    const std::int64_t want =
        clamp_to_storage<QT>(ref_div_round(std::int64_t{a.raw()} * b.raw(), QT::frac_bits));
    ASSERT_EQ((a * b).raw(), want) << show(a) << " * " << show(b) << " = " << show(a * b);
  }
}

TEST(FixedQ, MultiplyMatchesRoundedExactProduct) {
  std::mt19937_64 rng(2024);
  check_random_products<Q1_31>(rng);
  check_random_products<Q2_30>(rng);
  check_random_products<Q16_16>(rng);
  check_random_products<Q1_15>(rng);
  check_random_products<Q2_14>(rng);
}

// Products landing exactly on half an LSB round away from zero; to-even would
// give 2 for 2.5 LSB, truncation would give 0 for 0.5 LSB.
TEST(FixedQ, MultiplyRoundsTiesAwayFromZero) {
  const Q1_31 half(0.5);
  EXPECT_Q_RAW(Q1_31::from_raw(1) * half, 1);         // 0.5 LSB
  EXPECT_Q_RAW(Q1_31::from_raw(-1) * half, -1);       // -0.5 LSB
  EXPECT_Q_RAW(Q1_31::from_raw(3) * half, 2);         // 1.5 LSB
  EXPECT_Q_RAW(Q1_31::from_raw(5) * half, 3);         // 2.5 LSB
  EXPECT_Q_RAW(Q1_31::from_raw(-5) * half, -3);       // -2.5 LSB
  EXPECT_Q_RAW(Q1_31::from_raw(1) * Q1_31(0.25), 0);  // 0.25 LSB
  EXPECT_Q_RAW(Q1_31::from_raw(3) * Q1_31(0.25), 1);  // 0.75 LSB
  EXPECT_Q_RAW(Q1_15::from_raw(5) * Q1_15(0.5), 3);
  EXPECT_Q_RAW(Q1_15::from_raw(-5) * Q1_15(0.5), -3);
  EXPECT_Q_RAW(Q16_16::from_raw(5) * Q16_16(0.5), 3);
}

TEST(FixedQ, MultiplySaturatesAtTheRails) {
  EXPECT_Q_RAW(Q1_31::min() * Q1_31::min(), kI32Max);  // (-1)(-1) = +1 -> rail
  EXPECT_Q_RAW(Q1_31::min() * Q1_31::max(), kI32Min + 1);
  EXPECT_Q_RAW(Q1_31::max() * Q1_31::max(), kI32Max - 1);  // (1-e)^2 = 1 - 2e + e^2
  EXPECT_Q_RAW(Q1_15::min() * Q1_15::min(), kI16Max);
  EXPECT_Q_RAW(Q2_30::min() * Q2_30::min(), kI32Max);  // (-2)(-2) = 4
  EXPECT_Q_RAW(Q16_16(200) * Q16_16(200), kI32Max);
  EXPECT_Q_RAW(Q16_16(-200) * Q16_16(200), kI32Min);
  EXPECT_Q_RAW(Q16_16::min() * Q16_16::min(), kI32Max);
}

TEST(FixedQ, MultiplyIsOddInEachArgument) {
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<std::int32_t> dist(kI32Min + 1, kI32Max);
  for (int i = 0; i < kRandomCases; ++i) {
    const auto a = Q1_31::from_raw(dist(rng));
    const auto b = Q1_31::from_raw(dist(rng));
    ASSERT_EQ((-a * b).raw(), (-(a * b)).raw()) << show(a) << " * " << show(b);
    ASSERT_EQ((a * b).raw(), (b * a).raw()) << show(a) << " * " << show(b);
  }
}

// ------------------------------------------------- mixed formats, casts

TEST(FixedQ, MixedFormatMultiply) {
  std::mt19937_64 rng(31);
  std::uniform_int_distribution<std::int32_t> d32(kI32Min, kI32Max);
  std::uniform_int_distribution<std::int32_t> d16(kI16Min, kI16Max);
  for (int i = 0; i < kRandomCases; ++i) {
    const auto a = Q1_31::from_raw(d32(rng));
    const auto b = Q2_30::from_raw(d32(rng));
    const auto c = Q1_15::from_raw(static_cast<std::int16_t>(d16(rng)));
    const std::int64_t ab = std::int64_t{a.raw()} * b.raw();  // 61 fraction bits
    ASSERT_EQ((sora::mul<Q1_31>(a, b)).raw(), clamp_to_storage<Q1_31>(ref_div_round(ab, 30)))
        << show(a) << " * " << show(b);
    ASSERT_EQ((sora::mul<Q2_30>(a, b)).raw(), clamp_to_storage<Q2_30>(ref_div_round(ab, 31)))
        << show(a) << " * " << show(b);
    const std::int64_t ac = std::int64_t{a.raw()} * c.raw();  // 46 fraction bits
    ASSERT_EQ((sora::mul<Q1_15>(a, c)).raw(), clamp_to_storage<Q1_15>(ref_div_round(ac, 31)))
        << show(a) << " * " << show(c);
    ASSERT_EQ((sora::mul<Q1_31>(c, a)).raw(), clamp_to_storage<Q1_31>(ref_div_round(ac, 15)))
        << show(c) << " * " << show(a);
    // Two Q1.15 make an exact Q2.30 (no rounding at all).
    ASSERT_EQ((sora::mul<Q2_30>(c, c)).raw(), std::int64_t{c.raw()} * c.raw()) << show(c);
  }
  EXPECT_Q_RAW(sora::mul<Q1_31>(Q1_31::min(), Q2_30::min()), kI32Max);     // (-1)(-2) = 2
  EXPECT_Q_RAW(sora::mul<Q2_30>(Q1_31::min(), Q1_31::min()), 0x40000000);  // +1 fits Q2.30
}

TEST(FixedQ, CastRoundsAndSaturates) {
  EXPECT_Q_RAW(sora::q_cast<Q1_31>(Q2_30(1.5)), kI32Max);
  EXPECT_Q_RAW(sora::q_cast<Q1_31>(Q2_30(-1.5)), kI32Min);
  EXPECT_Q_RAW(sora::q_cast<Q1_31>(Q2_30(0.75)), 0x60000000);
  EXPECT_Q_RAW(sora::q_cast<Q2_30>(Q1_31::min()), -0x40000000);
  EXPECT_Q_RAW(sora::q_cast<Q2_30>(Q1_31::from_raw(1)), 1);    // 0.5 LSB of Q2.30: away
  EXPECT_Q_RAW(sora::q_cast<Q2_30>(Q1_31::from_raw(-1)), -1);  // -0.5 LSB: away
  EXPECT_Q_RAW(sora::q_cast<Q1_15>(Q1_31::from_raw(0x8000)), 1);
  EXPECT_Q_RAW(sora::q_cast<Q1_15>(Q1_31::from_raw(0x7FFF)), 0);
  EXPECT_Q_RAW(sora::q_cast<Q1_15>(Q1_31::max()), kI16Max);  // rounds to 2^15: rail
  EXPECT_Q_RAW(sora::q_cast<Q1_15>(Q1_31::min()), kI16Min);
  EXPECT_Q_RAW(sora::q_cast<Q1_31>(Q1_15::min()), kI32Min);
  EXPECT_Q_RAW(sora::q_cast<Q1_31>(Q1_15::from_raw(-3)), -3 * 65536);
  EXPECT_Q_RAW(sora::q_cast<Q1_15>(Q16_16(2)), kI16Max);
  EXPECT_Q_RAW(sora::q_cast<Q2_14>(Q1_15::min()), -0x4000);
  EXPECT_Q_RAW(sora::q_cast<Q1_15>(Q2_14::min()), kI16Min);  // -2 -> -1 rail
  EXPECT_Q_RAW(sora::q_cast<Q1_15>(Q2_14(0.5)), 0x4000);
  EXPECT_Q_RAW(sora::q_cast<Q16_16>(Q1_31(-0.5)), -0x8000);
}

}  // namespace
