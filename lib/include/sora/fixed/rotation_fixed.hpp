// SPDX-License-Identifier: MIT
// sora — rotation conversions in fixed point: log / exp map, rotation matrix,
// and binary angles <-> Q4.28 rad. Quaternion -> Euler is in euler_fixed.hpp.
//
// Formats (and why):
//   quaternion       Quat<Q2_30>   the integrator's state; w = 1.0 exact.
//   rotation vector  Vec3<Q4_28>   rad; |phi| <= pi fits with 2.5x headroom.
//   rotation matrix  Mat3<Q2_30>   elements in [-1, 1]: Q2.30 holds +1 exactly
//                                  (identity -> identity bit for bit, and 1 +
//                                  trace needs no special case), Q1.31 cannot.
//   binary angle     std::int32_t  full turn = 2^32, so 2^30 is 90 degrees and
//                                  the range is [-2^31, 2^31) = [-pi, pi);
//                                  INT32_MIN stands for pi (the float core's
//                                  ranges are (-pi, pi]: the rad helper below
//                                  maps INT32_MIN to +pi).
// Conventions and edge behaviour follow the float core (sora/rotation.hpp);
// each function states its own. No input is invalid: every raw value of every
// component is accepted (non-unit quaternions are used for their direction).
//
// Method: only the fixed helpers of fixed_math.hpp (isqrt, atan2_bam32) and
// trig.hpp (sincos_bam32); integer arithmetic in int64 with every bound stated
// where it is formed; every dropped bit rounded to nearest (ties away from
// zero). Divisions (64-bit, __aeabi_uldivmod on Cortex-M0) appear only where
// a length must be divided out: 3 in the log map, 4 in the exp map, 4 in
// matrix -> quaternion; quaternion -> matrix uses shift-and-subtract long
// division instead (9 x 30 steps) to be correctly rounded. Freestanding: no
// libm, no heap, no exceptions, no floating point at run time (the constants
// are rounded from double at compile time).
//
// Errors against double references on the exact value of the input
// (tests/fixed_rotation_test.cpp holds the tolerances and their budgets), in
// LSB of the output format, per component:
//                           format      tolerance  measured max
//   log map                 Q4.28 rad   1.6        1.51
//   exp map                 Q2.30       1.5        1.22
//   quaternion -> matrix    Q2.30       0.5        0.50 (correctly rounded)
//   matrix -> quaternion    Q2.30       1.5        1.11
//   rad <-> binary angle                0.5        0.50 (correctly rounded)
#pragma once

#include "sora/detail/require_cxx17.hpp"  // first: a clear error below C++17

#include <cstddef>
#include <cstdint>
#include <limits>

#include "sora/fixed/fixed_math.hpp"
#include "sora/fixed/q.hpp"
#include "sora/fixed/trig.hpp"
#include "sora/mat3.hpp"
#include "sora/quat.hpp"
#include "sora/scalar.hpp"
#include "sora/vec3.hpp"

namespace sora {

namespace detail {

/// Index of the highest set bit of v > 0 (0..63), from msb_index.
constexpr int msb_index64(std::uint64_t v) {
  const auto hi = static_cast<std::uint32_t>(v >> 32);
  return hi != 0 ? 32 + msb_index(hi) : msb_index(static_cast<std::uint32_t>(v));
}

/// round(n / d) for n >= 0, d > 0 (no overflow: n + d/2 < 2^64 at every call).
constexpr std::uint64_t div_round_u64(std::uint64_t n, std::uint64_t d) {
  return (n + d / 2) / d;
}

/// round(n / d) for d > 0, |n| < 2^63 - d: the sign of n applied to the
/// rounded quotient of the magnitudes, so ties go away from zero.
constexpr std::int64_t div_round(std::int64_t n, std::uint64_t d) {
  const auto m = static_cast<std::int64_t>(div_round_u64(abs_u64(n), d));
  return n < 0 ? -m : m;
}

/// A vector of N int64 components rescaled by an exact power of two.
template <std::size_t N>
struct Scaled {
  std::int64_t c[N] = {};
  int shift = 0;  ///< c = input * 2^shift (rounded when shift < 0)
  bool zero = true;
};

/// v * 2^s with s chosen so that max |c_i| is in [2^29, 2^30], or as it is
/// when already in [2^29, max_mag]: left shifts (exact) for small inputs, a
/// rounded right shift only for max |v_i| > max_mag. Unit quaternions, whose
/// largest component is in [1/2, 1] = [2^29, 2^30] raw, always pass
/// unchanged. Inputs |v_i| < 2^40; max_mag >= 2^30.
template <std::size_t N>
constexpr Scaled<N> prescale(const std::int64_t (&v)[N],
                             std::uint64_t max_mag = std::uint64_t{1} << 30) {
  Scaled<N> out;
  std::uint64_t m = 0;
  for (std::int64_t x : v) m = abs_u64(x) > m ? abs_u64(x) : m;
  if (m == 0) return out;
  out.zero = false;
  int s = 0;
  while (m > max_mag) {  // at most 10 times; rounding m rounds every |c_i| <= m below it too
    ++s;
    m = 0;
    for (std::int64_t x : v) {
      const std::uint64_t a = abs_u64(shift_right_half_away<std::int64_t>(x, s));
      m = a > m ? a : m;
    }
  }
  if (s > 0) {
    for (std::size_t i = 0; i < N; ++i) out.c[i] = shift_right_half_away<std::int64_t>(v[i], s);
    out.shift = -s;
    return out;
  }
  s = 29 - msb_index64(m) > 0 ? 29 - msb_index64(m) : 0;
  for (std::size_t i = 0; i < N; ++i) out.c[i] = v[i] * (std::int64_t{1} << s);  // |c_i| <= 2^30
  out.shift = s;
  return out;
}

/// Sum of squares (callers bound it below 2^64: 3 raw int32 squares, or 4 of
/// magnitude < 2^31).
template <std::size_t N>
constexpr std::uint64_t sum_sq(const std::int64_t (&c)[N]) {
  std::uint64_t n2 = 0;
  for (std::int64_t x : c) n2 += abs_u64(x) * abs_u64(x);
  return n2;
}

/// Doubles the prescaled vector s (exactly) until its squared length is in
/// [2^62, 2^64), so that its length, from isqrt, has 32 significant bits.
/// Returns the squared length. s must not be zero.
template <std::size_t N>
constexpr std::uint64_t lengthen(Scaled<N>& s) {
  std::uint64_t n2 = sum_sq(s.c);
  while (n2 < (std::uint64_t{1} << 62)) {  // at most 31 times (n2 >= 1)
    n2 *= 4;
    for (std::int64_t& x : s.c) x *= 2;
    ++s.shift;
  }
  return n2;
}

/// atan2_bam32 of a pair of int64 values (|y|, |x| < 2^62): both are scaled
/// down by the same rounded power of two until they fit int32. The pair's
/// scale does not matter to atan2; the rounding moves the angle by at most
/// 0.45 LSB when a shift is needed (the larger value keeps >= 2^30, and two
/// roundings of 1/2 move the direction by <= 0.71 / 2^30 rad).
constexpr std::uint32_t atan2_bam32_wide(std::int64_t y, std::int64_t x) {
  const std::uint64_t m = abs_u64(y) > abs_u64(x) ? abs_u64(y) : abs_u64(x);
  if (m <= 0x7FFFFFFFu)
    return atan2_bam32(static_cast<std::int32_t>(y), static_cast<std::int32_t>(x));
  // m < 2^(msb + 1); after a shift by msb - 30 both are <= 2^31 - 1 rounded,
  // i.e. <= 2^31: one more bit when rounding reached 2^31.
  int r = msb_index64(m) - 30;
  if (shift_right_half_away<std::int64_t>(static_cast<std::int64_t>(m), r) > 0x7FFFFFFF) ++r;
  return atan2_bam32(static_cast<std::int32_t>(shift_right_half_away<std::int64_t>(y, r)),
                     static_cast<std::int32_t>(shift_right_half_away<std::int64_t>(x, r)));
}

/// u as a two's-complement int32 (u >= 2^31 -> u - 2^32) without the
/// implementation-defined narrowing conversion.
constexpr std::int32_t bam_signed(std::uint32_t u) {
  return u < 0x80000000u ? static_cast<std::int32_t>(u)
                         : static_cast<std::int32_t>(u - 0x80000000u) - 0x7FFFFFFF - 1;
}

/// A Q2.30 raw value from an int64 that is known to be near [-2^30, 2^30].
constexpr Q2_30 q2_30_raw(std::int64_t v) {
  return Q2_30::from_raw(saturate<std::int32_t>(v));
}

// Constants, rounded to nearest from double at compile time.
/// pi * 2^29 (< 2^31) to nearest, for small corrections (eps * v in trig).
inline constexpr std::int64_t kPiQ29 =
    static_cast<std::int64_t>(Constants<double>::pi * 0x1p29 + 0.5);
/// pi * 2^29 = 1686629713.06 as an integer part and 32 fraction bits (good
/// to ~1e-15 relative, as kTwo33OverPi below; the integer alone is 1.5e-10
/// off, 0.25 LSB of Q4.28 at pi).
inline constexpr std::uint64_t kPiQ29Int =
    static_cast<std::uint64_t>(Constants<double>::pi * 0x1p29);
inline constexpr std::uint64_t kPiQ29Frac = static_cast<std::uint64_t>(
    (Constants<double>::pi * 0x1p29 - static_cast<double>(kPiQ29Int)) * 0x1p32 + 0.5);
/// x * pi * 2^29 for x <= 2^32, truncated (< 2^62.7; loses < 2 units).
/// A binary angle a is a * 2pi/2^32 rad = a * pi * 2^29 / 2^60 rad.
constexpr std::uint64_t times_pi_q29(std::uint64_t x) {
  return x * kPiQ29Int + ((x * kPiQ29Frac) >> 32);
}
/// 2^33 / pi = 2734261102.68 as an integer part and 64 fraction bits, in two
/// words: the binary expansion of 2/pi (0xA2F9836E.4E441529FC2757D1...,
/// the digits Payne-Hanek argument reductions tabulate), here written out
/// because a double quotient holds only 21 of the fraction bits. The
/// truncated constant is below 2^33/pi by less than 2^-64.
inline constexpr std::uint64_t kTwo33OverPiInt = 0xA2F9836Eu;
inline constexpr std::uint64_t kTwo33OverPiFrac1 = 0x4E441529u;  ///< fraction bits 1..32
inline constexpr std::uint64_t kTwo33OverPiFrac2 = 0xFC2757D1u;  ///< fraction bits 33..64
// The double quotient's fraction (a multiple of 2^-21, rounded) is within
// 2^-22 of the written-out one, i.e. 2^10 units of frac1.
static_assert(kTwo33OverPiInt == static_cast<std::uint64_t>(0x1p33 / Constants<double>::pi) &&
                  abs((0x1p33 / Constants<double>::pi - static_cast<double>(kTwo33OverPiInt)) *
                          0x1p32 -
                      static_cast<double>(kTwo33OverPiFrac1)) <= 0x1p10,
              "the written-out 2^33/pi agrees with the double quotient's 21 fraction bits");

/// floor(x * 2^33/pi) for x <= 2^32, exactly, except when x * 2^33/pi is
/// within x 2^-64 < 2^-32 below an integer (then it may be one less). The
/// binary angle of x rad is x 2^32/(2 pi) = x 2^31/pi, so for a Q4.28 raw x
/// it is this / 2^30, for its half angle / 2^31. Products: x * frac2 < 2^64,
/// x * frac1 + carry < 2^63 + 2^32, the sum < 2^63.4.
constexpr std::uint64_t times_two33_over_pi(std::uint64_t x) {
  const std::uint64_t low = (x * kTwo33OverPiFrac1 + ((x * kTwo33OverPiFrac2) >> 32)) >> 32;
  return x * kTwo33OverPiInt + low;
}

/// sin and cos in Q1.31 units, in [-2^31, 2^31] (so +-1 is exact).
struct SinCos64 {
  std::int64_t sin;
  std::int64_t cos;
};

/// Within this many LSB of a multiple of 90 degrees, the component of
/// sincos_bam32 that is +-INT32_MAX (its clamp of +-1) is exactly +-1 when
/// rounded: 1 - cos(14000 * 2pi/2^32) = 2.1e-10 = 0.45 LSB of Q1.31 < 1/2.
inline constexpr std::uint32_t kSinCosUnclampLsb = 14000;

/// sin and cos of the binary angle a + frac * 2^-16 (|frac| <= 2^16, i.e.
/// within one LSB): sincos_bam32(a) with its clamp undone near the axes
/// (kSinCosUnclampLsb: so angle 0 gives exactly (0, 1) and products of such
/// rotations stay exact), turned by delta = frac 2^-16 2pi/2^32 rad to first
/// order, sin(x + delta) = s + c delta, cos(x + delta) = c - s delta (the
/// delta^2/2 term is below 1.1e-18, 2^-29 LSB). The fraction keeps a half
/// angle that falls between two binary angles from costing up to 0.5 LSB of
/// angle (0.8 LSB of Q2.30).
constexpr SinCos64 sincos_bam32_fine(std::uint32_t a, std::int32_t frac) {
  const SinCosQ31 sc = sincos_bam32(a);
  std::int64_t s = sc.sin.raw(), c = sc.cos.raw();
  const std::uint32_t in_quadrant = a & 0x3FFFFFFFu;
  const std::uint32_t to_axis = in_quadrant < (1u << 29) ? in_quadrant : (1u << 30) - in_quadrant;
  if (to_axis <= kSinCosUnclampLsb) {
    constexpr std::int64_t one = std::int64_t{1} << 31;
    auto unclamp = [](std::int64_t v) {
      return v == 0x7FFFFFFF ? one : (v == -0x7FFFFFFF ? -one : v);
    };
    s = unclamp(s);
    c = unclamp(c);
  }
  // v delta in Q1.31 = v frac pi / 2^47 = ((v frac) / 2^16) (pi 2^29) / 2^60;
  // |v frac| <= 2^47, so the first factor is <= 2^31 and the product < 2^62.
  auto turn = [frac](std::int64_t v) {
    return shift_right_half_away<std::int64_t>(
        shift_right_half_away<std::int64_t>(v * frac, 16) * kPiQ29, 60);
  };
  auto clamp = [](std::int64_t v) {
    constexpr std::int64_t one = std::int64_t{1} << 31;
    return v > one ? one : (v < -one ? -one : v);
  };
  return {clamp(s + turn(c)), clamp(c - turn(s))};
}

}  // namespace detail

/// pi in Q4.28 (raw 0x3243F6A9).
inline constexpr Q4_28 kPiQ4_28 =
    Q4_28::from_raw(static_cast<std::int32_t>(Constants<double>::pi * 0x1p28 + 0.5));

/// A binary angle (full turn 2^32, read as signed: [-pi, pi)) in Q4.28 rad,
/// in (-pi, pi]: INT32_MIN gives +pi, as the float core's ranges do.
/// Rounded to nearest (max error 0.5 LSB of Q4.28 and ~1e-6 LSB from pi).
constexpr Q4_28 rad_q4_28_from_bam(std::int32_t angle) {
  if (angle == std::numeric_limits<std::int32_t>::min()) return kPiQ4_28;
  // a * 2pi/2^32 rad = |a| * pi 2^29 / 2^32 in 2^-28 units.
  const auto m =
      static_cast<std::int32_t>((detail::times_pi_q29(detail::abs_u64(angle)) + (1u << 31)) >> 32);
  return Q4_28::from_raw(angle < 0 ? -m : m);
}

/// The binary angle of x rad (Q4.28), wrapped to [-2^31, 2^31) (any x is
/// valid; +pi gives INT32_MIN, the same angle). Correctly rounded: round(x
/// 8/pi), with times_two33_over_pi's floor of x 2^33/pi exact except within
/// 2^-32 of an integer, i.e. within 2^-62 LSB of a tie, and no |raw| <= 2^31
/// comes that close: x 8/pi is at least 1.66e-10 LSB (2^-32.5, at |raw| =
/// 66810431) from every half integer, checked once for all 2^31 magnitudes
/// with 128-bit integers and the 96-bit constant (error < 2^-63 LSB);
/// tests/fixed_rotation_test.cpp checks a stride against long double.
constexpr std::int32_t bam_from_rad_q4_28(Q4_28 x) {
  // |raw| <= 2^31: the magnitude's product is < 2^62.4; the sign and the wrap
  // mod 2^32 are applied in unsigned arithmetic.
  const std::uint64_t m =
      (detail::times_two33_over_pi(detail::abs_u64(x.raw())) + (std::uint64_t{1} << 29)) >> 30;
  const auto u = static_cast<std::uint32_t>(m);  // mod 2^32
  return detail::bam_signed(x.raw() < 0 ? 0u - u : u);
}

/// log map: the rotation vector (Q4.28 rad) of q, |phi| <= pi, as
/// rotation_vector_from_quat: q need not be unit (only its direction is
/// used); q and -q give the same result (w < 0 is wrapped), except at w = 0
/// exactly (angle pi) where the sign follows vec(q); the zero quaternion and
/// the identity give the zero vector.
/// Method: theta = 2 atan2(|v|, w) by CORDIC, phi = theta v / |v| with |v|
/// from isqrt at 32 significant bits.
/// Max error 1.6 LSB of Q4.28 (6e-9 rad) per component (kLogMapTolLsb; 1.51
/// measured): atan2's 0.82 LSB of the half angle, doubled, is most of it.
/// Cost: isqrt64, atan2_bam32, 3 divisions.
constexpr Vec3<Q4_28> rotation_vector_from_quat(const Quat<Q2_30>& q) {
  const std::int64_t in[4] = {q.w.raw(), q.x.raw(), q.y.raw(), q.z.raw()};
  const detail::Scaled<4> p = detail::prescale(in);  // max |c| in [2^29, 2^30]
  if (p.zero) return {};
  const bool flip = p.c[0] < 0;
  const std::int64_t w = flip ? -p.c[0] : p.c[0];
  detail::Scaled<3> v;
  for (int i = 0; i < 3; ++i) v.c[i] = flip ? -p.c[i + 1] : p.c[i + 1];
  if (v.c[0] == 0 && v.c[1] == 0 && v.c[2] == 0) return {};
  // |v| at 32 bits; w follows the same exact scaling (w <= 2^30, at most 31
  // doublings: w * 2^shift <= 2^61).
  const std::uint64_t n = isqrt64_rounded(detail::lengthen(v));  // [2^31, 2^32]
  const std::int64_t w_scaled = w * (std::int64_t{1} << v.shift);
  const std::uint32_t half =
      detail::atan2_bam32_wide(static_cast<std::int64_t>(n), w_scaled);  // [0, 2^30]
  // theta = 2 half 2pi/2^32 rad = half pi 2^29 / 2^59 rad; in 2^-30 rad units
  // half * pi 2^29 / 2^29, < 2^31.7.
  const std::uint64_t theta = (detail::times_pi_q29(half) + (std::uint64_t{1} << 28)) >> 29;
  // phi_i = theta v_i / |v|, 2^-30 -> 2^-28: / (4 n). theta * |v_i| < 2^31.7 * 2^32.
  Vec3<Q4_28> phi;
  for (int i = 0; i < 3; ++i) {
    const auto m =
        static_cast<std::int64_t>(detail::div_round_u64(theta * detail::abs_u64(v.c[i]), 4 * n));
    phi[i] = Q4_28::from_raw(static_cast<std::int32_t>(v.c[i] < 0 ? -m : m));  // <= pi 2^28
  }
  return phi;
}

/// exp map: the quaternion (cos(theta/2), sin(theta/2) phi/theta) of the
/// rotation vector phi (Q4.28 rad, theta = |phi|), as quat_from_rotation_vector.
/// Every input is valid: angles past pi wrap naturally (|phi| = 2 pi gives
/// -identity), and the zero vector gives the identity exactly.
/// Method: theta from isqrt (32 bits plus the remainder's fraction), the
/// half angle as a binary angle, sin/cos from sincos_bam32.
/// Max error 1.5 LSB of Q2.30 per component (kExpMapTolLsb; 1.22 measured);
/// |q|^2 within a few LSB of 1. Cost: isqrt64, sincos_bam32, 4 divisions.
constexpr Quat<Q2_30> quat_from_rotation_vector(const Vec3<Q4_28>& phi_rad) {
  // The raw components as they are (3 squares <= 3 * 2^62 fit), lengthened
  // exactly to 32-bit length.
  detail::Scaled<3> p;
  p.c[0] = phi_rad.x.raw();
  p.c[1] = phi_rad.y.raw();
  p.c[2] = phi_rad.z.raw();
  if (p.c[0] == 0 && p.c[1] == 0 && p.c[2] == 0) return Quat<Q2_30>::identity();
  const auto root = detail::isqrt_rem(detail::lengthen(p));  // root in [2^31, 2^32)
  const std::uint64_t r = root.root;
  const std::uint64_t r_nearest = r + (root.rem > r ? 1u : 0u);  // isqrt64_rounded
  // theta = (r + rem / (2r)) 2^-(28 + shift) rad: the remainder's fraction
  // (16 bits; the first-order correction is exact to 1/(2r) < 2^-32 of a unit).
  const std::uint64_t frac16 = detail::div_round_u64(root.rem << 16, 2 * r);  // rem <= 2r < 2^33
  // Half-angle binary angle = (theta/2) 2^31/pi = (r + frac) 2^33/pi / 2^(31 + shift),
  // shift in [0, 31]: < 2^63.4, the fraction adds < 2^32.
  const std::uint64_t scaled =
      detail::times_two33_over_pi(r) + ((frac16 * detail::kTwo33OverPiInt) >> 16);
  // Integer part mod 2^32, and the fraction in 2^-16 LSB for sincos_bam32_fine
  // (down >= 31, so the shift by down - 16 is >= 15).
  const int down = 31 + p.shift;
  const auto half = static_cast<std::uint32_t>(scaled >> down);
  const std::uint64_t below = scaled - ((scaled >> down) << down);
  const auto frac =
      static_cast<std::int32_t>((below + (std::uint64_t{1} << (down - 17))) >> (down - 16));
  const detail::SinCos64 sc = detail::sincos_bam32_fine(half, frac);
  // q_i = sin * c_i / |c|, Q1.31 -> Q2.30: / (2|c|), |c| to nearest (a
  // relative error below 2^-32, < 0.25 LSB). |sin * c_i| <= 2^31 (2^32 - 1) < 2^63.
  Quat<Q2_30> out;
  out.w = detail::q2_30_raw(detail::shift_right_half_away<std::int64_t>(sc.cos, 1));
  out.x = detail::q2_30_raw(detail::div_round(sc.sin * p.c[0], 2 * r_nearest));
  out.y = detail::q2_30_raw(detail::div_round(sc.sin * p.c[1], 2 * r_nearest));
  out.z = detail::q2_30_raw(detail::div_round(sc.sin * p.c[2], 2 * r_nearest));
  return out;
}

namespace detail {

/// q / |q| with components in units of 2^-31 (|u_i| <= 2^31), for any
/// non-zero q (int64 components, |q_i| < 2^40); zero gives the identity.
struct UnitQ31 {
  std::int64_t w, x, y, z;
};
constexpr UnitQ31 unit_q31(const std::int64_t (&q)[4]) {
  Scaled<4> p = prescale(q, 0x7FFFFFFFu);  // unchanged unless some |q_i| >= 2^31
  if (p.zero) return {std::int64_t{1} << 31, 0, 0, 0};
  // 4 squares < 4 * 2^62 = 2^64; lengthened to [2^62, 2^64).
  const std::uint64_t n = isqrt64_rounded(lengthen(p));  // [2^31, 2^32]
  // |c_i| <= n < 2^32 (the length bounds each component): c_i 2^31 < 2^63.
  auto u = [n](std::int64_t c) { return div_round(c * (std::int64_t{1} << 31), n); };
  return {u(p.c[0]), u(p.c[1]), u(p.c[2]), u(p.c[3])};
}

}  // namespace detail

namespace detail {

/// round(num * 2^bits / den) for num <= den, den > 0, by restoring long
/// division one bit at a time (the remainder stays below den; a doubling past
/// 2^64 is caught by its carry bit, and the unsigned subtraction is then still
/// exact), ties away from zero: the correctly rounded quotient. No hardware
/// or library division.
constexpr std::uint64_t div_shifted_round(std::uint64_t num, std::uint64_t den, int bits) {
  std::uint64_t q = num >= den ? 1u : 0u;  // num <= den
  std::uint64_t rem = num - q * den;
  for (int i = 0; i < bits; ++i) {
    const bool carry = (rem >> 63) != 0;
    rem <<= 1;
    q <<= 1;
    if (carry || rem >= den) {
      rem -= den;
      q |= 1u;
    }
  }
  return q + (rem >= den - rem ? 1u : 0u);
}

}  // namespace detail

/// Rotation matrix of q (columns = body axes in the reference frame), as
/// matrix_from_quat: a non-unit q is treated as q/|q|; the zero quaternion
/// gives the identity. Elements Q2.30 in [-1, 1] (identity exact).
/// Method: the homogeneous form, every element an exact integer polynomial
/// divided by |q|^2 = n2,
///   R00 = (w^2 + x^2 - y^2 - z^2) / n2,   R01 = 2(xy - wz) / n2, ...
/// by long division: every element is the correctly rounded value for the
/// given q, max error 0.5 LSB (kMatrixTolLsb), for every input but one with
/// a component of exactly -2 (INT32_MIN), which halves q first (rounded).
/// Cost: 9 long divisions of 30 or 31 steps; no isqrt.
constexpr Mat3<Q2_30> matrix_from_quat(const Quat<Q2_30>& q) {
  const std::int64_t in[4] = {q.w.raw(), q.x.raw(), q.y.raw(), q.z.raw()};
  const detail::Scaled<4> p = detail::prescale(in, 0x7FFFFFFFu);  // |c_i| < 2^31
  if (p.zero) return Mat3<Q2_30>::identity();
  const std::int64_t w = p.c[0], x = p.c[1], y = p.c[2], z = p.c[3];
  // Every product is < 2^62, so a sum or difference of two fits int64 and
  // n2 (four squares) fits uint64. Each numerator is at most n2 (diagonal)
  // or n2/2 (off-diagonal, doubled by one more quotient bit) in magnitude:
  // the quotients are <= 2^30.
  const std::int64_t wwxx = w * w + x * x, yyzz = y * y + z * z;
  const std::int64_t wwyy = w * w + y * y, xxzz = x * x + z * z;
  const std::int64_t wwzz = w * w + z * z, xxyy = x * x + y * y;
  const std::uint64_t n2 = static_cast<std::uint64_t>(wwxx) + static_cast<std::uint64_t>(yyzz);
  auto e = [n2](std::int64_t num, int bits) {
    const auto m =
        static_cast<std::int64_t>(detail::div_shifted_round(detail::abs_u64(num), n2, bits));
    return detail::q2_30_raw(num < 0 ? -m : m);
  };
  auto diag = [&e](std::int64_t plus, std::int64_t minus) { return e(plus - minus, 30); };
  auto off = [&e](std::int64_t v) { return e(v, 31); };
  Mat3<Q2_30> r;
  // clang-format off
  r.m[0][0] = diag(wwxx, yyzz);   r.m[0][1] = off(x * y - w * z); r.m[0][2] = off(x * z + w * y);
  r.m[1][0] = off(x * y + w * z); r.m[1][1] = diag(wwyy, xxzz);   r.m[1][2] = off(y * z - w * x);
  r.m[2][0] = off(x * z - w * y); r.m[2][1] = off(y * z + w * x); r.m[2][2] = diag(wwzz, xxyy);
  // clang-format on
  return r;
}

/// Unit quaternion (w >= 0) of a rotation matrix, as quat_from_matrix:
/// Shepperd's choice of the largest of the four diagonal combinations, then
/// normalised (isqrt, 4 divisions). Every raw matrix is valid; a matrix that
/// is not orthogonal gives the normalised result of the formula, the zero
/// matrix the identity. Max error 1.5 LSB of Q2.30 per component
/// (kMatrixToQuatTolLsb; 1.11 measured) for a rotation matrix rounded to Q2.30.
constexpr Quat<Q2_30> quat_from_matrix(const Mat3<Q2_30>& r) {
  auto m = [&r](int i, int j) { return std::int64_t{r.m[i][j].raw()}; };  // |m| <= 2^31
  constexpr std::int64_t one = std::int64_t{1} << 30;
  const std::int64_t trace = m(0, 0) + m(1, 1) + m(2, 2);
  std::int64_t q[4] = {};  // each |q_i| <= 4 * 2^31 < 2^40
  if (trace >= m(0, 0) && trace >= m(1, 1) && trace >= m(2, 2)) {
    q[0] = one + trace;
    q[1] = m(2, 1) - m(1, 2);
    q[2] = m(0, 2) - m(2, 0);
    q[3] = m(1, 0) - m(0, 1);
  } else if (m(0, 0) >= m(1, 1) && m(0, 0) >= m(2, 2)) {
    q[0] = m(2, 1) - m(1, 2);
    q[1] = one + m(0, 0) - m(1, 1) - m(2, 2);
    q[2] = m(0, 1) + m(1, 0);
    q[3] = m(0, 2) + m(2, 0);
  } else if (m(1, 1) >= m(2, 2)) {
    q[0] = m(0, 2) - m(2, 0);
    q[1] = m(0, 1) + m(1, 0);
    q[2] = one + m(1, 1) - m(0, 0) - m(2, 2);
    q[3] = m(1, 2) + m(2, 1);
  } else {
    q[0] = m(1, 0) - m(0, 1);
    q[1] = m(0, 2) + m(2, 0);
    q[2] = m(1, 2) + m(2, 1);
    q[3] = one + m(2, 2) - m(0, 0) - m(1, 1);
  }
  if (q[0] < 0) {
    for (std::int64_t& v : q) v = -v;
  }
  const detail::UnitQ31 u = detail::unit_q31(q);
  auto c = [](std::int64_t v) {
    return detail::q2_30_raw(detail::shift_right_half_away<std::int64_t>(v, 1));
  };
  return {c(u.w), c(u.x), c(u.y), c(u.z)};
}

}  // namespace sora
