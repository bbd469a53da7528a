// SPDX-License-Identifier: MIT
// sora — Euler angles in all 24 conventions the SORA paper counts.
//
// 12 axis sequences (6 Tait–Bryan: xyz xzy yxz yzx zxy zyx; 6 proper Euler:
// xyx xzx yxy yzy zxz zyz), each about the reference axes (extrinsic: every
// rotation about a fixed reference axis) or about the body axes (intrinsic:
// every rotation about the body's current axis). Angles are listed in the
// order they are applied:
//   reference, sequence "abc", angles (a1, a2, a3):  q = q_c(a3) (x) q_b(a2) (x) q_a(a1)
//   body,      sequence "abc", angles (a1, a2, a3):  q = q_a(a1) (x) q_b(a2) (x) q_c(a3)
// so body "abc" (a1, a2, a3) is the same rotation as reference "cba" (a3, a2, a1).
// Aerospace yaw–pitch–roll is body zyx.
//
// Ranges of euler_from_quat: a1, a3 in (-pi, pi]; a2 in [-pi/2, pi/2]
// (Tait–Bryan) or [0, pi] (proper Euler).
// Gimbal lock (a2 = +-pi/2 Tait–Bryan, 0 or pi proper): only a1 + a3 or
// a1 - a3 is defined. Documented choice: a3 = 0 and a1 carries the whole
// rotation about the first axis. The lock branch is taken when the middle
// angle is within a few ulps of the lock (see gimbal_lock_tolerance); near but
// outside it the general formula is used, and the angles, though individually
// ill-conditioned, still reproduce q to rounding.
#pragma once

#include "sora/detail/require_cxx17.hpp"  // first: a clear error below C++17

#include <cstdint>

#include "sora/mat3.hpp"
#include "sora/quat.hpp"
#include "sora/rotation.hpp"

namespace sora {

enum class EulerAxes : std::uint8_t {
  xyz,
  xzy,
  yxz,
  yzx,
  zxy,
  zyx,  // Tait–Bryan
  xyx,
  xzx,
  yxy,
  yzy,
  zxz,
  zyz,  // proper Euler
};

enum class EulerFrame : std::uint8_t {
  reference,  ///< extrinsic: rotations about the fixed reference axes
  body,       ///< intrinsic: rotations about the moving body axes
};

struct EulerConvention {
  EulerAxes axes;
  EulerFrame frame;
};

/// Three angles in rad, in the order of application.
template <typename T>
struct EulerAngles {
  T a1{};
  T a2{};
  T a3{};
};

/// Axis indices (0 = x, 1 = y, 2 = z) of each sequence, in order.
struct EulerAxisIndices {
  int first;
  int second;
  int third;
  constexpr bool proper() const { return first == third; }
};

constexpr EulerAxisIndices axis_indices(EulerAxes axes) {
  switch (axes) {
    case EulerAxes::xyz:
      return {0, 1, 2};
    case EulerAxes::xzy:
      return {0, 2, 1};
    case EulerAxes::yxz:
      return {1, 0, 2};
    case EulerAxes::yzx:
      return {1, 2, 0};
    case EulerAxes::zxy:
      return {2, 0, 1};
    case EulerAxes::zyx:
      return {2, 1, 0};
    case EulerAxes::xyx:
      return {0, 1, 0};
    case EulerAxes::xzx:
      return {0, 2, 0};
    case EulerAxes::yxy:
      return {1, 0, 1};
    case EulerAxes::yzy:
      return {1, 2, 1};
    case EulerAxes::zxz:
      return {2, 0, 2};
    case EulerAxes::zyz:
      return {2, 1, 2};
  }
  return {0, 1, 2};
}

/// Lower-case name of a sequence ("zyx"), for messages and tools.
constexpr const char* to_string(EulerAxes axes) {
  switch (axes) {
    case EulerAxes::xyz:
      return "xyz";
    case EulerAxes::xzy:
      return "xzy";
    case EulerAxes::yxz:
      return "yxz";
    case EulerAxes::yzx:
      return "yzx";
    case EulerAxes::zxy:
      return "zxy";
    case EulerAxes::zyx:
      return "zyx";
    case EulerAxes::xyx:
      return "xyx";
    case EulerAxes::xzx:
      return "xzx";
    case EulerAxes::yxy:
      return "yxy";
    case EulerAxes::yzy:
      return "yzy";
    case EulerAxes::zxz:
      return "zxz";
    case EulerAxes::zyz:
      return "zyz";
  }
  return "?";
}

inline constexpr EulerAxes all_euler_axes[12] = {
    EulerAxes::xyz, EulerAxes::xzy, EulerAxes::yxz, EulerAxes::yzx, EulerAxes::zxy, EulerAxes::zyx,
    EulerAxes::xyx, EulerAxes::xzx, EulerAxes::yxy, EulerAxes::yzy, EulerAxes::zxz, EulerAxes::zyz};

/// Middle-angle distance from gimbal lock (rad) below which a3 is set to 0.
template <typename T>
inline constexpr T gimbal_lock_tolerance = T(8) * Constants<T>::eps;

namespace detail {

template <typename T>
constexpr T quat_component(const Quat<T>& q, int axis) {
  return axis == 0 ? q.x : (axis == 1 ? q.y : q.z);
}

// Rotation by angle_rad about coordinate axis 0/1/2.
template <typename T>
constexpr Quat<T> axis_rotation(int axis, T angle_rad) {
  const SinCos<T> sc = sora::sincos(T(0.5) * angle_rad);
  Quat<T> q{sc.cos, T(0), T(0), T(0)};
  if (axis == 0)
    q.x = sc.sin;
  else if (axis == 1)
    q.y = sc.sin;
  else
    q.z = sc.sin;
  return q;
}

// Wraps an angle in [-3 pi, 3 pi] into (-pi, pi].
template <typename T>
constexpr T wrap_pi(T a) {
  constexpr T two_pi = T(2) * Constants<T>::pi;
  if (a > Constants<T>::pi) a -= two_pi;
  if (a > Constants<T>::pi) a -= two_pi;
  if (a <= -Constants<T>::pi) a += two_pi;
  if (a <= -Constants<T>::pi) a += two_pi;
  return a;
}

}  // namespace detail

/// Unit quaternion of Euler angles (rad) in the given convention.
/// Non-finite angles give the identity.
template <typename T>
constexpr Quat<T> quat_from_euler(const EulerAngles<T>& e, EulerConvention conv) {
  if (!is_finite(e.a1) || !is_finite(e.a2) || !is_finite(e.a3)) return Quat<T>::identity();
  const EulerAxisIndices ax = axis_indices(conv.axes);
  const Quat<T> q1 = detail::axis_rotation(ax.first, e.a1);
  const Quat<T> q2 = detail::axis_rotation(ax.second, e.a2);
  const Quat<T> q3 = detail::axis_rotation(ax.third, e.a3);
  return conv.frame == EulerFrame::body ? q1 * q2 * q3 : q3 * q2 * q1;
}

/// Euler angles (rad) of q in the given convention; q need not be unit. A zero
/// or non-finite q gives all zeros. Ranges and gimbal-lock choice: see top.
///
/// Method: the direct quaternion formula of E. Bernardes and S. Viollet,
/// "Quaternion to Euler angles conversion: a direct, general and
/// computationally efficient method", PLoS ONE 17(11) e0276302, 2022. A
/// Tait–Bryan sequence i-j-k is rotated by 45 degrees about j into the proper
/// sequence i-j-i; the middle angle then comes from one atan2 of two norms and
/// the outer ones from the half sum and half difference.
template <typename T>
constexpr EulerAngles<T> euler_from_quat(const Quat<T>& q_in, EulerConvention conv) {
  // Zero angles for a zero q (not the identity's formula result, which is
  // off 0 by roundings); any other finite q gives its direction's angles,
  // also when |q|^2 under- or overflows (rescaled as in normalized()).
  if (!is_finite(q_in) || !(detail::rescale_for_norm<T>(q_in).n2 > T(0))) return {};
  const Quat<T> q = normalized(q_in);
  const EulerAxisIndices ax = axis_indices(conv.axes);
  // The formula is stated for reference axes; a body sequence is the reversed
  // reference sequence with the outer angles swapped.
  const bool body = conv.frame == EulerFrame::body;
  const int i = body ? ax.third : ax.first;
  const int j = ax.second;
  const bool proper = ax.proper();
  const int k = proper ? 3 - i - j : (body ? ax.first : ax.third);
  // Sign of the permutation (i, j, k): +1 for cyclic orders.
  const T sign = ((j - i + 3) % 3 == 1) ? T(1) : T(-1);
  const T qi = detail::quat_component(q, i);
  const T qj = detail::quat_component(q, j);
  const T qk = detail::quat_component(q, k) * sign;
  T a, b, c, d;
  if (proper) {
    a = q.w;
    b = qi;
    c = qj;
    d = qk;
  } else {
    a = q.w - qj;
    b = qi + qk;
    c = qj + q.w;
    d = qk - qi;
  }
  const T ab = sora::sqrt(a * a + b * b);
  const T cd = sora::sqrt(c * c + d * d);
  const T middle = T(2) * sora::atan2(cd, ab);  // in [0, pi]
  T first;
  T third;
  const T lock_tol = gimbal_lock_tolerance<T>;
  const bool locked = middle <= lock_tol || middle >= Constants<T>::pi - lock_tol;
  if (!locked) {
    const T half_sum = sora::atan2(b, a);
    const T half_diff = sora::atan2(d, c);
    first = half_sum - half_diff;
    third = half_sum + half_diff;
  } else {
    first = third = T(0);  // replaced below
  }
  EulerAngles<T> out{};
  T a2 = middle;
  if (!proper) {
    third *= sign;
    a2 = middle - Constants<T>::half_pi;
  }
  if (!locked) {
    out = body ? EulerAngles<T>{third, a2, first} : EulerAngles<T>{first, a2, third};
    out.a1 = detail::wrap_pi(out.a1);
    out.a3 = detail::wrap_pi(out.a3);
    return out;
  }
  // Gimbal lock: a3 = 0, so q is the product of the first two rotations only.
  // Solve the first one exactly from q and the known middle rotation.
  const Quat<T> q_mid = detail::axis_rotation(ax.second, a2);
  const Quat<T> q_first = body ? q * conjugate(q_mid) : conjugate(q_mid) * q;
  out.a1 =
      detail::wrap_pi(T(2) * sora::atan2(detail::quat_component(q_first, ax.first), q_first.w));
  out.a2 = a2;
  out.a3 = T(0);
  return out;
}

template <typename T>
constexpr Mat3<T> matrix_from_euler(const EulerAngles<T>& e, EulerConvention conv) {
  return matrix_from_quat(quat_from_euler(e, conv));
}

template <typename T>
constexpr EulerAngles<T> euler_from_matrix(const Mat3<T>& r, EulerConvention conv) {
  return euler_from_quat(quat_from_matrix(r), conv);
}

}  // namespace sora
