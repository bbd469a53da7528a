// SPDX-License-Identifier: MIT
// Contract tests for sora/fixed/trig.hpp (sin/cos of a binary angle, Q1.31).
//
// References: double std::sin / std::cos from <cmath>, independent of the
// core's constexpr sin that builds the table. The sweeps are the ones
// tools/sora-trig-error prints (tools/trig_error/trig_error.hpp), so the
// figures quoted in trig.hpp are the ones tested here.
#include "sora/fixed/trig.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>

#include "fixed_test_util.hpp"
#include "trig_error.hpp"

namespace {

using sora::sincos_bam16;
using sora::sincos_bam32;
using sora::SinCosQ31;
using sora_test::raw_str;
using sora_test::uraw_str;

constexpr std::int32_t kI32Max = std::numeric_limits<std::int32_t>::max();

// The accuracy contract: at most 2 LSB of Q1.31 (~9.3e-10) anywhere.
constexpr double kContractMaxLsb = 2.0;
// The figures trig.hpp quotes, rounded up in the last digit: max over all
// 2^32 angles 1.0068 LSB (sora-trig-error --all; every subset tested here
// stays within it; the 2^24 sweep measures 1.0048), rms 0.4086 LSB. A change
// that makes them worse must update the quote.
constexpr double kQuotedMaxLsb = 1.007;
constexpr double kQuotedRmsLsb = 0.409;

constexpr std::uint32_t kQuarter = std::uint32_t{1} << 30;
constexpr std::uint32_t kSegment = std::uint32_t{1} << 23;  // one table step, 90/128 deg

using sora_tools::error_lsb;

double rad_of_bam32(std::uint32_t a) {
  return static_cast<double>(a) * sora_tools::rad_per_lsb(32);
}

std::string describe(std::uint32_t angle, const SinCosQ31& r) {
  return "angle " + uraw_str(angle) + ": sin " + raw_str(r.sin.raw()) + " (ref " +
         std::to_string(std::ldexp(std::sin(rad_of_bam32(angle)), 31)) + "), cos " +
         raw_str(r.cos.raw()) + " (ref " +
         std::to_string(std::ldexp(std::cos(rad_of_bam32(angle)), 31)) + ")";
}

std::string describe(const char* what, const sora_tools::ErrorStats& e) {
  return std::string(what) + ": max " + std::to_string(e.max_lsb) + " LSB, rms " +
         std::to_string(e.rms_lsb) + " LSB over " + std::to_string(e.count) + " angles; worst at " +
         uraw_str(e.worst_angle) + ", raw " + raw_str(e.worst_raw) + ", reference " +
         std::to_string(std::ldexp(e.worst_reference, 31)) + " LSB";
}

void expect_stats_within_quote(const char* what, const sora_tools::ErrorStats& e) {
  EXPECT_LE(e.max_lsb, kContractMaxLsb) << describe(what, e);
  EXPECT_LE(e.max_lsb, kQuotedMaxLsb) << describe(what, e);
  EXPECT_LE(e.rms_lsb, kQuotedRmsLsb) << describe(what, e);
  EXPECT_EQ(e.int32_min_count, 0u) << describe(what, e);
}

// ------------------------------------------------------------------ table

TEST(FixedTrig, TableMatchesIndependentRegeneration) {
  static_assert(sizeof(sora::detail::kQuarterSine) <= 1024, "table budget is 1 KiB");
  static_assert(
      (sora::detail::kQuarterSineSegments & (sora::detail::kQuarterSineSegments - 1)) == 0,
      "power-of-two table");
  const double step =
      std::acos(-1.0) / 2.0 / static_cast<double>(sora::detail::kQuarterSineSegments);
  for (std::uint32_t i = 0; i <= sora::detail::kQuarterSineSegments; ++i) {
    const auto want = static_cast<std::uint32_t>(std::llround(std::ldexp(std::sin(i * step), 31)));
    EXPECT_EQ(sora::detail::kQuarterSine.entry[i], want)
        << "entry " << i << ": have " << uraw_str(sora::detail::kQuarterSine.entry[i])
        << ", <cmath> gives " << uraw_str(want);
  }
}

// ------------------------------------------------------- exact values

TEST(FixedTrig, CompileTimeEvaluation) {
  static_assert(sincos_bam32(0).sin.raw() == 0 && sincos_bam32(0).cos.raw() == kI32Max);
  static_assert(sincos_bam32(kQuarter).sin.raw() == kI32Max);
  static_assert(sincos_bam32(3 * kQuarter).sin.raw() == -kI32Max);
  static_assert(sincos_bam16(0x8000).cos.raw() == -kI32Max);
  SUCCEED();
}

// 0, 90, 180, 270 degrees, and +-1, +-2 LSB around each: exact at the
// boundary (the nearest Q1.31, with +1 and -1 clamped to +-INT32_MAX),
// within the quoted error around it, never INT32_MIN.
TEST(FixedTrig, QuadrantBoundaries) {
  struct Exact {
    std::uint32_t angle;
    std::int32_t sin;
    std::int32_t cos;
  };
  const Exact exact[] = {{0, 0, kI32Max},
                         {kQuarter, kI32Max, 0},
                         {2 * kQuarter, 0, -kI32Max},
                         {3 * kQuarter, -kI32Max, 0}};
  for (const Exact& e : exact) {
    const SinCosQ31 r = sincos_bam32(e.angle);
    EXPECT_EQ(r.sin.raw(), e.sin) << describe(e.angle, r);
    EXPECT_EQ(r.cos.raw(), e.cos) << describe(e.angle, r);
    for (std::int32_t off = -2; off <= 2; ++off) {
      const std::uint32_t a = e.angle + static_cast<std::uint32_t>(off);  // wraps mod 2^32
      const SinCosQ31 n = sincos_bam32(a);
      const double rad = rad_of_bam32(a);
      EXPECT_LE(error_lsb(n.sin.raw(), std::sin(rad)), kQuotedMaxLsb) << describe(a, n);
      EXPECT_LE(error_lsb(n.cos.raw(), std::cos(rad)), kQuotedMaxLsb) << describe(a, n);
      EXPECT_NE(n.sin.raw(), std::numeric_limits<std::int32_t>::min()) << describe(a, n);
      EXPECT_NE(n.cos.raw(), std::numeric_limits<std::int32_t>::min()) << describe(a, n);
    }
  }
  // The same boundaries through the 16-bit entry point.
  EXPECT_EQ(sincos_bam16(0x0000).cos.raw(), kI32Max);
  EXPECT_EQ(sincos_bam16(0x4000).sin.raw(), kI32Max);
  EXPECT_EQ(sincos_bam16(0x8000).sin.raw(), 0);
  EXPECT_EQ(sincos_bam16(0xC000).sin.raw(), -kI32Max);
  EXPECT_EQ(sincos_bam16(0xC000).cos.raw(), 0);
}

// --------------------------------------------------------- exhaustive sweeps

// 2^24 evenly spaced 32-bit angles (every k * 256). Plain build 0.6 s, the
// ASan+UBSan twin 0.9 s: both run the full sweep (no strided subset needed).
TEST(FixedTrig, Sweep32BitEvenlySpaced) {
  const auto e = sora_tools::measure_bam32(0, 256, std::uint64_t{1} << 24);
  expect_stats_within_quote("sin bam32", e.sin);
  expect_stats_within_quote("cos bam32", e.cos);
}

// Angles with all low bits populated (a Weyl sequence with the odd golden-ratio
// step), which the k * 256 sweep never has.
TEST(FixedTrig, Sweep32BitAllLowBits) {
  const auto e = sora_tools::measure_bam32(0x12345679u, 0x9E3779B9u, std::uint64_t{1} << 22);
  expect_stats_within_quote("sin bam32 weyl", e.sin);
  expect_stats_within_quote("cos bam32 weyl", e.cos);
}

TEST(FixedTrig, Sweep16BitExhaustive) {
  const auto e = sora_tools::measure_bam16();
  EXPECT_EQ(e.sin.count, 65536u);
  expect_stats_within_quote("sin bam16", e.sin);
  expect_stats_within_quote("cos bam16", e.cos);
}

// ------------------------------------------------------------- properties

void expect_symmetries(std::uint32_t a) {
  const SinCosQ31 r = sincos_bam32(a);
  const SinCosQ31 neg = sincos_bam32(0u - a);
  const SinCosQ31 half = sincos_bam32(a + 2 * kQuarter);
  const SinCosQ31 mirror = sincos_bam32(kQuarter - a);
  ASSERT_EQ(neg.sin.raw(), -r.sin.raw()) << "sin(-a) != -sin(a) at " << describe(a, r);
  ASSERT_EQ(neg.cos.raw(), r.cos.raw()) << "cos(-a) != cos(a) at " << describe(a, r);
  ASSERT_EQ(half.sin.raw(), -r.sin.raw()) << "sin(a+180) != -sin(a) at " << describe(a, r);
  ASSERT_EQ(half.cos.raw(), -r.cos.raw()) << "cos(a+180) != -cos(a) at " << describe(a, r);
  ASSERT_EQ(mirror.sin.raw(), r.cos.raw()) << "sin(90-a) != cos(a) at " << describe(a, r);
  ASSERT_EQ(mirror.cos.raw(), r.sin.raw()) << "cos(90-a) != sin(a) at " << describe(a, r);
}

// The symmetries trig.hpp promises, bit for bit. They were checked once on
// all 2^32 inputs (3 min); here: a prime-stride sweep around the circle,
// plus every segment midpoint (where the nearest-entry choice is a tie) and
// its neighbours, which is where a careless tie rule would break them.
TEST(FixedTrig, SymmetriesAreExact) {
  constexpr std::uint32_t kStride =
      4099;  // prime: the sweep visits every residue mod small powers of 2
  std::uint32_t a = 0;
  for (int k = 0; k < (1 << 20); ++k, a += kStride) expect_symmetries(a);
  for (std::uint32_t j = 0; j < 4 * sora::detail::kQuarterSineSegments; ++j) {
    const std::uint32_t mid = j * kSegment + kSegment / 2;
    for (std::uint32_t off : {0u - 1u, 0u, 1u}) expect_symmetries(mid + off);
    for (std::uint32_t off : {0u - 1u, 0u, 1u}) expect_symmetries(j * kSegment + off);
  }
}

// sin never decreases across the first quadrant: checked on a stride-64
// sweep and densely (every angle) around each switch from one table entry
// to the next.
TEST(FixedTrig, SinIsMonotoneInFirstQuadrant) {
  std::int32_t prev = sincos_bam32(0).sin.raw();
  for (std::uint32_t a = 64; a <= kQuarter; a += 64) {
    const std::int32_t s = sincos_bam32(a).sin.raw();
    ASSERT_GE(s, prev) << "at " << uraw_str(a);
    prev = s;
  }
  for (std::uint32_t j = 0; j < sora::detail::kQuarterSineSegments; ++j) {
    const std::uint32_t mid = j * kSegment + kSegment / 2;
    prev = sincos_bam32(mid - 512).sin.raw();
    for (std::uint32_t a = mid - 511; a <= mid + 512; ++a) {
      const std::int32_t s = sincos_bam32(a).sin.raw();
      ASSERT_GE(s, prev) << "at " << uraw_str(a);
      prev = s;
    }
  }
}

// The 16-bit entry point is the 32-bit one at angle * 2^16.
TEST(FixedTrig, Bam16IsBam32Scaled) {
  for (std::uint32_t a = 0; a <= 0xFFFFu; ++a) {
    const SinCosQ31 r16 = sincos_bam16(static_cast<std::uint16_t>(a));
    const SinCosQ31 r32 = sincos_bam32(a << 16);
    ASSERT_EQ(r16.sin.raw(), r32.sin.raw()) << describe(a << 16, r32);
    ASSERT_EQ(r16.cos.raw(), r32.cos.raw()) << describe(a << 16, r32);
  }
}

}  // namespace
