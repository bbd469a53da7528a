// SPDX-License-Identifier: MIT
// sora — sin and cos of a binary angle, in Q1.31, from a quarter-wave table.
//
// Angles are binary angles (BAM): an unsigned integer where a full turn is
// 2^32 (sincos_bam32) or 2^16 (sincos_bam16), so wrap-around is free and
// every input is valid. 2^30 is 90 degrees; one LSB of a 32-bit angle is
// 2 pi / 2^32 = 1.46e-9 rad.
//
// Method. A 129-entry table holds sin over the first quadrant at
// theta_i = i * (pi/2) / 128; cos theta_i = sin theta_(128-i) is the same table
// read backwards. The angle is split into the nearest entry theta_i and a
// remainder delta with |delta| <= (pi/2)/256 = 6.14e-3 rad, and
//   sin(theta_i + delta) = S (1 - h) + C sd        cos(theta_i + delta) = C (1 - h) - S sd
// with S = sin theta_i, C = cos theta_i and the short series
//   h  = 1 - cos delta = delta^2/2 - delta^4/24   (next term delta^6/720 < 1e-16)
//   sd = sin delta     = delta - delta^3/6        (next term delta^5/120 < 1e-13)
// all in unsigned integer arithmetic (the table entries, h and |sd| are
// non-negative; the sign of delta picks add or subtract), rounded to nearest
// once at the end. Each quadrant is the first one rotated: no table entry is
// ever negated, so the CMSIS-DSP-style failure (negating a -1.0 = INT32_MIN
// entry) cannot happen.
//
// Cost per call: 6 multiplies 32x32->64 (delta, delta^2, and the four products
// with S and C), 3 multiplies 32x32->32 (of operands cut to ~16 bits:
// delta^2/6, delta^4, delta^3), no division, two table reads. Each 64-bit product is
// detail::mul_wide_u (sora/fixed/mul_wide.hpp): one UMULL on M3/M4/M7, four
// MULS on Cortex-M0 (rather than libgcc's 64 x 64 __aeabi_lmul).
//
// Output. Q1.31 cannot hold +1.0, so the result is clamped to
// [-INT32_MAX, INT32_MAX] = [-(1 - 2^-31), 1 - 2^-31]: sin(90 deg) = cos(0) =
// INT32_MAX, and sin(270 deg) = cos(180 deg) = -INT32_MAX (not INT32_MIN, so
// the output keeps the exact symmetries below and any result can be negated
// safely). Exact for every input (bit for bit, by construction; checked once
// on all 2^32 inputs, and tested on a sweep plus every tie point):
//   sin(-a) = -sin(a), cos(-a) = cos(a), sin(a + 2^31) = -sin(a),
//   sin(2^30 - a) = cos(a)   (angles mod 2^32).
//
// Accuracy: error against double std::sin/std::cos, in LSB of Q1.31
// (2^-31 = 4.66e-10), measured by tools/sora-trig-error (the same sweeps run
// in tests/fixed_trig_test.cpp):
//                                                   max LSB   rms LSB
//   32-bit, 2^24 evenly spaced angles (k * 256)     1.0048    0.4085   (sin and cos alike)
//   32-bit, all 2^32 angles (sora-trig-error --all) 1.0068    0.4086
//   16-bit, all 65536 angles                        1.0000    0.4079
// Budget: half an LSB from the final rounding plus half an LSB from the
// rounding of the table entries (times cos delta ~ 1); the series and the
// intermediate truncations add < 0.01 LSB. 1.0000 is also the clamp at +1.
// No result is INT32_MIN. sin is non-decreasing over the first quadrant
// (checked on all 2^30 angles once; the test checks it around every entry).
#pragma once

#include "sora/detail/require_cxx17.hpp"  // first: a clear error below C++17

#include <cstdint>

#include "sora/fixed/mul_wide.hpp"
#include "sora/fixed/q.hpp"
#include "sora/scalar.hpp"

namespace sora {

/// sin and cos of one angle, both Q1.31, each in [-INT32_MAX, INT32_MAX] raw.
struct SinCosQ31 {
  Q1_31 sin;
  Q1_31 cos;
};

namespace detail {

/// Table segments per quarter turn (a power of two; the table has one more
/// entry, the guard at 90 degrees).
inline constexpr int kQuarterSineBits = 7;
inline constexpr std::uint32_t kQuarterSineSegments = std::uint32_t{1} << kQuarterSineBits;

/// sin(i * (pi/2) / 128) for i = 0..128, unsigned Q1.31 (entry = round(sin * 2^31),
/// so the guard entry is exactly 1.0 = 0x80000000 and every entry is exact to
/// half an LSB). 516 bytes of .rodata.
///
/// Provenance: generated at compile time by the constructor below, with the
/// core's own constexpr double sin (sora/scalar.hpp, ~1 ulp; no libm).
/// tests/fixed_trig_test.cpp regenerates every entry independently with
/// <cmath> std::sin and requires bit-identical entries; the measured error of
/// the resulting sin/cos is in the file comment above.
struct QuarterSineTable {
  std::uint32_t entry[kQuarterSineSegments + 1] = {};

  constexpr QuarterSineTable() {
    constexpr double step_rad = Constants<double>::half_pi / double(kQuarterSineSegments);
    for (std::uint32_t i = 0; i <= kQuarterSineSegments; ++i) {
      // sin >= 0 here, so adding 1/2 and truncating is round-to-nearest.
      entry[i] = static_cast<std::uint32_t>(sora::sin(double(i) * step_rad) * 0x1p31 + 0.5);
    }
  }
};

inline constexpr QuarterSineTable kQuarterSine{};

static_assert(sizeof(kQuarterSine) <= 1024, "the sine table must stay within 1 KiB");
static_assert(kQuarterSine.entry[0] == 0 && kQuarterSine.entry[kQuarterSineSegments] == 0x80000000u,
              "sin 0 = 0 and sin 90 deg = 1.0 exactly");

/// Output clamp: v (unsigned Q1.31, v <= 2^31 + 1) to at most INT32_MAX.
constexpr std::int32_t clamp_q31(std::uint64_t v) {
  return v > 0x7FFFFFFFu ? std::int32_t{0x7FFFFFFF} : static_cast<std::int32_t>(v);
}

}  // namespace detail

/// sin and cos of angle * 2 pi / 2^32 (full turn = 2^32). Every input is
/// valid. Accuracy and output range: see the file comment (max error 1.007
/// LSB of Q1.31 against double precision; never returns INT32_MIN).
constexpr SinCosQ31 sincos_bam32(std::uint32_t angle) {
  constexpr std::uint32_t kSegmentBits = 30 - detail::kQuarterSineBits;  // 23
  constexpr std::uint32_t kHalfSegment = std::uint32_t{1} << (kSegmentBits - 1);
  const std::uint32_t* const table = detail::kQuarterSine.entry;

  const std::uint32_t quadrant = angle >> 30;
  const std::uint32_t x = angle & 0x3FFFFFFFu;  // angle within the quadrant, 2^30 = 90 deg

  // Nearest entry; ties (x exactly between two entries) go towards the middle
  // of the quadrant, which makes x and 2^30 - x use mirrored entries (i and
  // 128 - i) and so gives the exact sin/cos symmetries.
  const std::uint32_t toward_middle = x >= (std::uint32_t{1} << 29) ? 1u : 0u;
  const std::uint32_t i = (x + kHalfSegment - toward_middle) >> kSegmentBits;  // 0..128
  const std::uint32_t x_i = i << kSegmentBits;
  const bool delta_negative = x < x_i;
  const std::uint32_t m = delta_negative ? x_i - x : x - x_i;  // |delta| in angle LSB, <= 2^22

  const std::uint32_t s = table[i];                                 // sin theta_i, Q1.31
  const std::uint32_t c = table[detail::kQuarterSineSegments - i];  // cos theta_i, Q1.31

  // Every factor below is held in 32 bits and widened only in the product,
  // so each 64-bit product is a 32x32->64 multiply (detail::mul_wide_u: UMULL
  // where it exists, four MULS on Cortex-M0 instead of libgcc's __aeabi_lmul).
  // |delta| in rad, units 2^-38: d = m * 2pi/2^32 * 2^38 = m * K / 2^22 with
  // K = round(pi * 2^29) (d < 1.69e9 < 2^31; K's rounding moves d by < 2^-38).
  constexpr std::uint32_t kRadScale =
      static_cast<std::uint32_t>(Constants<double>::pi * 0x1p29 + 0.5);
  const auto d = static_cast<std::uint32_t>(
      (detail::mul_wide_u(m, kRadScale) + (std::uint64_t{1} << 21)) >> 22);
  // h2 = delta^2 / 2 in units 2^-46 (d^2 * 2^-76 / 2 = (d^2 >> 31) * 2^-46), < 1.32e9.
  const auto h2 =
      static_cast<std::uint32_t>((detail::mul_wide_u(d, d) + (std::uint64_t{1} << 30)) >> 31);
  // g = delta^2 / 6 = h2 / 3 in units 2^-48: (h2 >> 14) * (2^16 / 3), < 1.77e9.
  // A 17x15-bit product, fits 32 bits; its truncation error is < 2^-33 rad^2.
  const std::uint32_t g = (h2 >> 14) * 21845u;
  // h = 1 - cos delta = h2 - h2 * g / 2 (delta^4/24), units 2^-46:
  // (h2 >> 15) [2^-31] * (g >> 16) [2^-32] = 2^-63; halved = 2^-64; >> 18 -> 2^-46.
  const std::uint32_t quartic = (h2 >> 15) * (g >> 16);  // < 1.1e9
  const std::uint32_t h = h2 - ((quartic + (std::uint32_t{1} << 17)) >> 18);
  // sd = sin |delta| = d - d * g (delta^3/6), units 2^-38:
  // (d >> 15) [2^-23] * (g >> 16) [2^-32] = 2^-55; >> 17 -> 2^-38.
  const std::uint32_t cubic = (d >> 15) * (g >> 16);  // < 1.4e9
  const std::uint32_t sd = d - ((cubic + (std::uint32_t{1} << 16)) >> 17);

  // Accumulate in units 2^-62: S << 31, S*h [2^-77] >> 15, C*sd [2^-69] >> 7.
  // Both sums are sin/cos of an angle in [0, 90 deg] and so non-negative; the
  // subtrahends never exceed the minuends (h < 2^-15, and the sd term is only
  // subtracted from the larger of S and C by at most sin|delta| of it), so
  // the unsigned arithmetic never wraps.
  const std::uint64_t s_cos =
      (std::uint64_t{s} << 31) - (detail::mul_wide_u(s, h) >> 15);  // S (1 - h)
  const std::uint64_t c_cos =
      (std::uint64_t{c} << 31) - (detail::mul_wide_u(c, h) >> 15);  // C (1 - h)
  const std::uint64_t c_sin = detail::mul_wide_u(c, sd) >> 7;       // C sin|delta|
  const std::uint64_t s_sin = detail::mul_wide_u(s, sd) >> 7;       // S sin|delta|
  const std::uint64_t sin_acc = delta_negative ? s_cos - c_sin : s_cos + c_sin;
  const std::uint64_t cos_acc = delta_negative ? c_cos + s_sin : c_cos - s_sin;

  // Round to Q1.31 (ties up = away from zero, the values are >= 0) and clamp.
  constexpr std::uint64_t kHalfLsb = std::uint64_t{1} << 30;
  const std::int32_t s0 = detail::clamp_q31((sin_acc + kHalfLsb) >> 31);
  const std::int32_t c0 = detail::clamp_q31((cos_acc + kHalfLsb) >> 31);

  // Rotate by whole quadrants; s0, c0 are in [0, INT32_MAX], so negation is safe.
  switch (quadrant) {
    case 0:
      return {Q1_31::from_raw(s0), Q1_31::from_raw(c0)};
    case 1:
      return {Q1_31::from_raw(c0), Q1_31::from_raw(-s0)};
    case 2:
      return {Q1_31::from_raw(-s0), Q1_31::from_raw(-c0)};
    default:
      return {Q1_31::from_raw(-c0), Q1_31::from_raw(s0)};
  }
}

/// sin and cos of angle * 2 pi / 2^16 (full turn = 2^16), Q1.31, with the
/// same accuracy and output range as sincos_bam32 (it is that function at
/// angle * 2^16).
constexpr SinCosQ31 sincos_bam16(std::uint16_t angle) {
  return sincos_bam32(static_cast<std::uint32_t>(angle) << 16);
}

}  // namespace sora
