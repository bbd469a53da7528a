// SPDX-License-Identifier: MIT
// sora — Euler angles in fixed point, all 24 conventions of sora/euler.hpp.
//
// Angles are binary angles: std::int32_t with a full turn = 2^32 (2^30 = 90
// degrees, 1 LSB = 2 pi / 2^32 = 1.46e-9 rad), in the order of application
// and with the same conventions as EulerAngles (sora/euler.hpp). Ranges of
// euler_bam_from_quat, read as signed:
//   a1, a3   [-2^31, 2^31), i.e. [-pi, pi); INT32_MIN is pi (the float
//            core's (-pi, pi] reports that angle as +pi)
//   a2       [-2^30, 2^30] Tait–Bryan; [0, 2^31] proper Euler, where 2^31
//            (pi) reads as INT32_MIN.
// rad_q4_28_from_bam (rotation_fixed.hpp) maps INT32_MIN to +pi, so
// euler_rad_q4_28 gives exactly the float ranges.
//
// Same method as euler_from_quat (Bernardes and Viollet, PLoS ONE 17(11)
// e0276302, 2022), with atan2_bam32 and isqrt64 in place of atan2 and sqrt,
// and the same gimbal-lock choice: a3 = 0 and a1 carries the rotation about
// the first axis. The lock branch is taken when the middle angle is within
// kGimbalLockToleranceBam of the lock (see there).
//
// Errors against the double core (tests/fixed_rotation_test.cpp):
//   euler_bam_from_quat: <= 3 LSB of binary angle (4.4e-9 rad) per angle
//     times sin(middle) for proper, cos(a2) for Tait–Bryan sequences (2.57
//     measured): away from the lock; towards it the outer angles are
//     ill-conditioned in fixed and floating point alike, and only the
//     round trip is bounded (<= 1.5e-8 rad, 1.26e-8 measured).
//   quat_from_euler_bam: <= 2.0 LSB of Q2.30 per component (1.90 measured).
#pragma once

#include "sora/detail/require_cxx17.hpp"  // first: a clear error below C++17

#include <cstdint>

#include "sora/euler.hpp"
#include "sora/fixed/fixed_math.hpp"
#include "sora/fixed/q.hpp"
#include "sora/fixed/rotation_fixed.hpp"
#include "sora/fixed/trig.hpp"
#include "sora/quat.hpp"

namespace sora {

/// Three binary angles (full turn 2^32) in the order of application.
struct EulerBam {
  std::int32_t a1 = 0;
  std::int32_t a2 = 0;
  std::int32_t a3 = 0;
};

/// Middle-angle distance from gimbal lock (binary-angle LSB) below which a3 is
/// set to 0: the role the float core's 8 eps plays for rounding in double.
/// A locked attitude rounded to Q2.30 lands up to ~1.1 LSB from the lock
/// (measured over every convention in tests/fixed_rotation_test.cpp: its
/// components move by 2^-31, and atan2 adds 2 x 0.82 LSB at most), so 4 LSB
/// recognises all of them; the rotation dropped by setting a3 = 0 is then at
/// most 4 LSB = 5.9e-9 rad, below the round-trip tolerance.
inline constexpr std::uint32_t kGimbalLockToleranceBam = 4;

namespace detail {

/// A quaternion with int64 components in some stated unit.
struct QuatI64 {
  std::int64_t w, x, y, z;
};

constexpr std::int64_t component(const QuatI64& q, int axis) {
  return axis == 0 ? q.x : (axis == 1 ? q.y : q.z);
}

/// a (x) b with every component rounded down by 2^shift. Each component is
/// a dot product of a with a signed permutation of b, so every partial sum
/// is bounded by |a| |b|; callers keep |a| |b| <= 2^62.5.
constexpr QuatI64 hamilton_round(const QuatI64& a, const QuatI64& b, int shift) {
  auto r = [shift](std::int64_t v) { return shift_right_half_away<std::int64_t>(v, shift); };
  return {r(a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z),
          r(a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y),
          r(a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x),
          r(a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w)};
}

/// Rotation by half angle `half` (binary angle of angle/2) about axis 0/1/2,
/// components in Q1.31 units.
constexpr QuatI64 axis_rotation_q31(int axis, std::uint32_t half) {
  const SinCosQ31 sc = sincos_bam32(half);
  QuatI64 q{sc.cos.raw(), 0, 0, 0};
  if (axis == 0)
    q.x = sc.sin.raw();
  else if (axis == 1)
    q.y = sc.sin.raw();
  else
    q.z = sc.sin.raw();
  return q;
}

/// Rotation by the binary angle a about axis 0/1/2, Q1.31 units, half angle
/// a/2 in [-pi/2, pi/2) (so w >= 0). An odd a has a half angle between two
/// binary angles, floor(a/2) + 1/2: sincos_bam32_fine takes the half LSB
/// rather than dropping it (0.8 LSB of Q2.30).
constexpr QuatI64 axis_rotation_bam(int axis, std::int32_t a) {
  const std::int32_t h = shift_right_floor<std::int32_t>(a, 1);
  const bool odd = std::int64_t{a} - 2 * std::int64_t{h} != 0;
  const SinCos64 sc = sincos_bam32_fine(static_cast<std::uint32_t>(h),
                                        odd ? 1 << 15 : 0);  // int32 -> uint32: mod 2^32
  QuatI64 q{sc.cos, 0, 0, 0};
  if (axis == 0)
    q.x = sc.sin;
  else if (axis == 1)
    q.y = sc.sin;
  else
    q.z = sc.sin;
  return q;
}

}  // namespace detail

/// Quaternion of binary Euler angles in the given convention, as
/// quat_from_euler: every input is valid (angles are mod 2^32). Unit to a few
/// LSB; max error 2.0 LSB of Q2.30 per component (kEulerToQuatTolLsb).
/// Cost: 3 sincos_bam32, two quaternion products, no division.
constexpr Quat<Q2_30> quat_from_euler_bam(const EulerBam& e, EulerConvention conv) {
  const EulerAxisIndices ax = axis_indices(conv.axes);
  const detail::QuatI64 q1 = detail::axis_rotation_bam(ax.first, e.a1);
  const detail::QuatI64 q2 = detail::axis_rotation_bam(ax.second, e.a2);
  const detail::QuatI64 q3 = detail::axis_rotation_bam(ax.third, e.a3);
  // Unit Q1.31 factors (|.| <= 1 + 2^-30): products of two are 2^-62 units,
  // rounded to Q1.31 (shift 31), then to Q2.30 (shift 32).
  const detail::QuatI64 r =
      conv.frame == EulerFrame::body
          ? detail::hamilton_round(detail::hamilton_round(q1, q2, 31), q3, 32)
          : detail::hamilton_round(detail::hamilton_round(q3, q2, 31), q1, 32);
  return {detail::q2_30_raw(r.w), detail::q2_30_raw(r.x), detail::q2_30_raw(r.y),
          detail::q2_30_raw(r.z)};
}

/// Euler angles (binary) of q in the given convention, as euler_from_quat:
/// q need not be unit (only its direction is used); the zero quaternion gives
/// all zeros. Ranges and gimbal lock: see the top of this file.
/// Cost: 2 isqrt64 and 3 atan2_bam32; at gimbal lock 2 atan2_bam32, a sincos
/// and a quaternion product instead. No division.
constexpr EulerBam euler_bam_from_quat(const Quat<Q2_30>& q_in, EulerConvention conv) {
  const std::int64_t in[4] = {q_in.w.raw(), q_in.x.raw(), q_in.y.raw(), q_in.z.raw()};
  const detail::Scaled<4> p = detail::prescale(in);  // max |c| in [2^29, 2^30]
  if (p.zero) return {};
  const detail::QuatI64 q{p.c[0], p.c[1], p.c[2], p.c[3]};
  const EulerAxisIndices ax = axis_indices(conv.axes);
  // As in euler_from_quat: the formula is stated for reference axes; a body
  // sequence is the reversed reference sequence with the outer angles swapped.
  const bool body = conv.frame == EulerFrame::body;
  const int i = body ? ax.third : ax.first;
  const int j = ax.second;
  const bool proper = ax.proper();
  const int k = proper ? 3 - i - j : (body ? ax.first : ax.third);
  // Sign of the permutation (i, j, k): + for the cyclic orders xy, yz, zx
  // (the float core's (j - i + 3) % 3 == 1, without a library division call).
  const bool cyclic = j == (i == 2 ? 0 : i + 1);
  const std::int64_t qi = detail::component(q, i);
  const std::int64_t qj = detail::component(q, j);
  const std::int64_t qk = cyclic ? detail::component(q, k) : -detail::component(q, k);
  // |a|..|d| <= 2^31 (sums of two prescaled components).
  const std::int64_t a = proper ? q.w : q.w - qj;
  const std::int64_t b = proper ? qi : qi + qk;
  const std::int64_t c = proper ? qj : qj + q.w;
  const std::int64_t d = proper ? qk : qk - qi;
  // Middle angle 2 atan2(|(c, d)|, |(a, b)|): the squared norms (<= 2^63, not
  // both 0 since q != 0) are scaled by 4^n into [2^62, 2^64) so the norms
  // keep 32 bits.
  std::uint64_t ab2 =
      detail::abs_u64(a) * detail::abs_u64(a) + detail::abs_u64(b) * detail::abs_u64(b);
  std::uint64_t cd2 =
      detail::abs_u64(c) * detail::abs_u64(c) + detail::abs_u64(d) * detail::abs_u64(d);
  while ((ab2 > cd2 ? ab2 : cd2) < (std::uint64_t{1} << 62)) {
    ab2 *= 4;
    cd2 *= 4;
  }
  const std::uint32_t half_middle =
      detail::atan2_bam32_wide(static_cast<std::int64_t>(isqrt64_rounded(cd2)),
                               static_cast<std::int64_t>(isqrt64_rounded(ab2)));
  const std::uint32_t middle = 2 * half_middle;  // [0, 2^31] = [0, pi]
  // a2 and its half (exact: a2 / 2 = half_middle or half_middle - 2^29).
  const std::uint32_t a2 = proper ? middle : middle - (std::uint32_t{1} << 30);
  const std::uint32_t a2_half = proper ? half_middle : half_middle - (std::uint32_t{1} << 29);
  const bool locked = middle <= kGimbalLockToleranceBam ||
                      middle >= (std::uint32_t{1} << 31) - kGimbalLockToleranceBam;
  if (!locked) {
    const std::uint32_t half_sum = detail::atan2_bam32_wide(b, a);
    const std::uint32_t half_diff = detail::atan2_bam32_wide(d, c);
    const std::uint32_t first = half_sum - half_diff;  // mod 2^32: the float's wrap_pi
    std::uint32_t third = half_sum + half_diff;
    if (!proper && !cyclic) third = 0u - third;
    const std::int32_t f = detail::bam_signed(first), m = detail::bam_signed(a2),
                       t = detail::bam_signed(third);
    return body ? EulerBam{t, m, f} : EulerBam{f, m, t};
  }
  // Gimbal lock: a3 = 0, so q is the product of the first two rotations only;
  // solve the first from q and the known middle rotation (q <= 2^30 per
  // component, q_mid Q1.31: |q| |q_mid| <= 2^62, back to q's units by 2^31).
  detail::QuatI64 q_mid = detail::axis_rotation_q31(ax.second, a2_half);
  const detail::QuatI64 mid_conj{q_mid.w, -q_mid.x, -q_mid.y, -q_mid.z};
  const detail::QuatI64 q_first =
      body ? detail::hamilton_round(q, mid_conj, 31) : detail::hamilton_round(mid_conj, q, 31);
  const std::uint32_t a1 =
      2 * detail::atan2_bam32_wide(detail::component(q_first, ax.first), q_first.w);
  return {detail::bam_signed(a1), detail::bam_signed(a2), 0};
}

/// The angles of e in Q4.28 rad with the float core's ranges (INT32_MIN -> +pi).
constexpr EulerAngles<Q4_28> euler_rad_q4_28(const EulerBam& e) {
  return {rad_q4_28_from_bam(e.a1), rad_q4_28_from_bam(e.a2), rad_q4_28_from_bam(e.a3)};
}

/// Binary angles of Q4.28 rad angles (each wrapped mod 2 pi, rounded).
constexpr EulerBam euler_bam_from_rad(const EulerAngles<Q4_28>& e) {
  return {bam_from_rad_q4_28(e.a1), bam_from_rad_q4_28(e.a2), bam_from_rad_q4_28(e.a3)};
}

}  // namespace sora
