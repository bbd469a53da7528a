// SPDX-License-Identifier: MIT
// sora — conversions between rotation representations.
//
// Rotation vector (the SORA vector phi = omega * dt: angle |phi|, axis
// phi/|phi|), axis-angle, unit quaternion and rotation matrix, both ways.
// Conventions are those of sora/conventions.hpp. Every function is total:
// degenerate input gives a documented result, never NaN (for finite input).
#pragma once

#include "sora/detail/require_cxx17.hpp"  // first: a clear error below C++17

#include <limits>

#include "sora/half_angle.hpp"
#include "sora/mat3.hpp"
#include "sora/quat.hpp"
#include "sora/vec3.hpp"

namespace sora {

/// An axis and an angle. Produced with a unit axis and 0 <= angle_rad <= pi.
template <typename T>
struct AxisAngle {
  Vec3<T> axis{T(1), T(0), T(0)};
  T angle_rad{};
};

/// exp map: the unit quaternion of rotation vector phi_rad,
/// (cos(|phi|/2), sin(|phi|/2)/|phi| * phi). Any finite angle is accepted (it
/// wraps naturally: |phi| = 2*pi gives -identity, the same rotation); past the
/// accurate range of sincos (sora/scalar.hpp) the angle is only nominal but the
/// result is still unit. Non-finite phi gives the identity.
template <typename T>
constexpr Quat<T> quat_from_rotation_vector(const Vec3<T>& phi_rad) {
  if (!is_finite(phi_rad)) return Quat<T>::identity();
  const T theta_sq = squared_norm(phi_rad);
  if (!is_finite(theta_sq)) {
    // |phi| beyond sqrt(max): form the axis from phi scaled by its largest
    // component so nothing overflows. Such an angle carries no digits below
    // a turn, but the result is still a unit quaternion, never NaN.
    const T scale = abs(phi_rad.x) > abs(phi_rad.y)
                        ? (abs(phi_rad.x) > abs(phi_rad.z) ? abs(phi_rad.x) : abs(phi_rad.z))
                        : (abs(phi_rad.y) > abs(phi_rad.z) ? abs(phi_rad.y) : abs(phi_rad.z));
    const Vec3<T> u = (T(1) / scale) * phi_rad;
    const T u_norm = norm(u);
    const SinCos<T> sc = sora::sincos((T(0.5) * scale) * u_norm);  // <= 0.87 max: no overflow
    return {sc.cos, sc.sin / u_norm * u.x, sc.sin / u_norm * u.y, sc.sin / u_norm * u.z};
  }
  const HalfAngle<T> h = half_angle(theta_sq);
  return {h.cos_half, h.sin_half_over_theta * phi_rad.x, h.sin_half_over_theta * phi_rad.y,
          h.sin_half_over_theta * phi_rad.z};
}

namespace detail {

// v^2 below which atan2(v, w)/v is replaced by its series
// (1/w)(1 - t^2/3 + t^4/5), t = v/w: the first omitted term t^6/7 is below
// eps for t^2 <= (7 eps)^(1/3); we use the smaller, simpler sqrt(eps).
template <typename T>
inline constexpr T log_series_limit_sq = sora::sqrt(Constants<T>::eps);

}  // namespace detail

/// log map: the rotation vector of q, with |phi| <= pi. q need not be unit
/// (it is normalised first); q and -q give the same result (w < 0 is
/// wrapped), except at exactly pi where the sign follows vec(q). A zero or
/// non-finite q gives the zero vector.
template <typename T>
constexpr Vec3<T> rotation_vector_from_quat(const Quat<T>& q_in) {
  // normalized() gives the identity, so the zero vector, for a zero q, and
  // the direction of any other finite q even when |q|^2 under- or overflows.
  if (!is_finite(q_in)) return {};
  Quat<T> q = normalized(q_in);
  if (q.w < T(0)) q = -q;
  const T v_sq = squared_norm(q.vec());
  T scale;  // theta / |vec(q)|, with theta = 2 atan2(|vec|, w)
  if (v_sq <= detail::log_series_limit_sq<T> * q.w * q.w) {
    const T t_sq = v_sq / (q.w * q.w);  // w >= 1/sqrt(2) here: safe division
    scale = (T(2) / q.w) * (T(1) - t_sq * (T(1) / T(3) - t_sq * (T(1) / T(5))));
  } else {
    const T v = sora::sqrt(v_sq);
    scale = T(2) * sora::atan2(v, q.w) / v;
  }
  return scale * q.vec();
}

/// Axis-angle of a rotation vector, for every finite phi_rad (|phi|^2 may
/// under- or overflow: phi is scaled by a power of two first). The angle is
/// |phi|, saturated at the largest finite T for a |phi| beyond it (3
/// components near the largest T). The zero vector gives axis x, angle 0
/// (any axis is right; x is the documented choice); so does a non-finite phi.
template <typename T>
constexpr AxisAngle<T> axis_angle_from_rotation_vector(const Vec3<T>& phi_rad) {
  if (!is_finite(phi_rad)) return {};
  const detail::NormRescaled<Vec3<T>, T> r = detail::rescale_for_norm<T>(phi_rad);
  if (!(r.n2 > T(0))) return {};
  const T theta_scaled = sora::sqrt(r.n2);
  // 1 / scale is a power of two: exact unless the angle itself overflows.
  const T theta = theta_scaled * (T(1) / r.scale);
  return {(T(1) / theta_scaled) * r.v, is_finite(theta) ? theta : std::numeric_limits<T>::max()};
}

/// Rotation vector of an axis-angle, for every finite axis and angle: the
/// axis need not be unit (it is normalised, also when its |axis|^2 under- or
/// overflows), and |angle_rad| / |axis| may exceed the largest T (the axis
/// is then made unit first, so |phi| <= |angle_rad|). A zero or non-finite
/// axis, or a non-finite angle, gives the zero vector.
template <typename T>
constexpr Vec3<T> rotation_vector_from_axis_angle(const AxisAngle<T>& aa) {
  if (!is_finite(aa.axis) || !is_finite(aa.angle_rad)) return {};
  const detail::NormRescaled<Vec3<T>, T> r = detail::rescale_for_norm<T>(aa.axis);
  if (!(r.n2 > T(0))) return {};
  const T n = sora::sqrt(r.n2);
  const Vec3<T> phi = (aa.angle_rad / n) * r.v;  // one rounding of the ratio
  if (is_finite(phi)) return phi;
  // angle / |axis| overflowed: the unit axis, clamped to [-1, 1] against
  // its rounding, times the angle cannot.
  const auto unit = [n](T c) {
    const T u = c / n;
    return u > T(1) ? T(1) : (u < T(-1) ? T(-1) : u);
  };
  return aa.angle_rad * Vec3<T>{unit(r.v.x), unit(r.v.y), unit(r.v.z)};
}

template <typename T>
constexpr Quat<T> quat_from_axis_angle(const AxisAngle<T>& aa) {
  return quat_from_rotation_vector(rotation_vector_from_axis_angle(aa));
}

/// Axis-angle of q with angle in [0, pi] (see rotation_vector_from_quat).
template <typename T>
constexpr AxisAngle<T> axis_angle_from_quat(const Quat<T>& q) {
  return axis_angle_from_rotation_vector(rotation_vector_from_quat(q));
}

/// Rotation matrix of q (columns = body axes in the reference frame). A
/// non-unit q is treated as q/|q| (the homogeneous form divides by |q|^2;
/// q is scaled by a power of two first when |q|^2 would under- or overflow,
/// so 2/|q|^2 is finite for every finite non-zero q); a zero or non-finite
/// q gives the identity.
template <typename T>
constexpr Mat3<T> matrix_from_quat(const Quat<T>& q_in) {
  const detail::NormRescaled<Quat<T>, T> scaled = detail::rescale_for_norm<T>(q_in);
  const T n_sq = scaled.n2;
  if (!(n_sq > T(0)) || !is_finite(n_sq)) return Mat3<T>::identity();
  const Quat<T>& q = scaled.v;
  const T s = T(2) / n_sq;
  const T xx = s * q.x * q.x, yy = s * q.y * q.y, zz = s * q.z * q.z;
  const T xy = s * q.x * q.y, xz = s * q.x * q.z, yz = s * q.y * q.z;
  const T wx = s * q.w * q.x, wy = s * q.w * q.y, wz = s * q.w * q.z;
  Mat3<T> r;
  // clang-format off
  r.m[0][0] = T(1) - (yy + zz); r.m[0][1] = xy - wz;           r.m[0][2] = xz + wy;
  r.m[1][0] = xy + wz;           r.m[1][1] = T(1) - (xx + zz); r.m[1][2] = yz - wx;
  r.m[2][0] = xz - wy;           r.m[2][1] = yz + wx;           r.m[2][2] = T(1) - (xx + yy);
  // clang-format on
  return r;
}

/// Unit quaternion of a rotation matrix, with w >= 0. Uses the largest of
/// the four diagonal combinations (Shepperd, J. Guidance Control 1(3), 1978)
/// so no small number is divided by. A matrix that is not exactly orthogonal
/// gives the normalised result of that formula; a non-finite or all-zero
/// matrix gives the identity.
template <typename T>
constexpr Quat<T> quat_from_matrix(const Mat3<T>& r) {
  if (!is_finite(r)) return Quat<T>::identity();
  const T trace = r.m[0][0] + r.m[1][1] + r.m[2][2];
  Quat<T> q;
  if (trace >= r.m[0][0] && trace >= r.m[1][1] && trace >= r.m[2][2]) {
    q = {T(1) + trace, r.m[2][1] - r.m[1][2], r.m[0][2] - r.m[2][0], r.m[1][0] - r.m[0][1]};
  } else if (r.m[0][0] >= r.m[1][1] && r.m[0][0] >= r.m[2][2]) {
    q = {r.m[2][1] - r.m[1][2], T(1) + r.m[0][0] - r.m[1][1] - r.m[2][2], r.m[0][1] + r.m[1][0],
         r.m[0][2] + r.m[2][0]};
  } else if (r.m[1][1] >= r.m[2][2]) {
    q = {r.m[0][2] - r.m[2][0], r.m[0][1] + r.m[1][0], T(1) + r.m[1][1] - r.m[0][0] - r.m[2][2],
         r.m[1][2] + r.m[2][1]};
  } else {
    q = {r.m[1][0] - r.m[0][1], r.m[0][2] + r.m[2][0], r.m[1][2] + r.m[2][1],
         T(1) + r.m[2][2] - r.m[0][0] - r.m[1][1]};
  }
  if (q.w < T(0)) q = -q;
  return normalized(q);
}

/// The SORA paper's eq. (3)-(4): the rotation matrix of a rotation by
/// theta = |phi| about the unit axis n = phi/theta (Rodrigues' formula),
///   R = cos(theta) I + (1 - cos(theta)) n n^T + sin(theta) [n]x.
/// Written with sin(theta)/theta and (1 - cos(theta))/theta^2 so that it
/// needs no axis and is exact down to phi = 0. This is an independent route
/// to the same matrix as matrix_from_quat(quat_from_rotation_vector(phi)).
template <typename T>
constexpr Mat3<T> matrix_from_rotation_vector(const Vec3<T>& phi_rad) {
  if (!is_finite(phi_rad)) return Mat3<T>::identity();
  const T theta_sq = squared_norm(phi_rad);
  if (!is_finite(theta_sq)) return matrix_from_quat(quat_from_rotation_vector(phi_rad));
  // From the half-angle factors: sin(theta) = 2 sin(theta/2) cos(theta/2),
  // 1 - cos(theta) = 2 sin^2(theta/2), so with s = sin(theta/2)/theta:
  // sin(theta)/theta = 2 s c and (1 - cos(theta))/theta^2 = 2 s^2.
  const HalfAngle<T> h = half_angle(theta_sq);
  const T a = T(2) * h.sin_half_over_theta * h.cos_half;
  const T b = T(2) * h.sin_half_over_theta * h.sin_half_over_theta;
  const T c = T(1) - b * theta_sq;  // cos(theta)
  const T x = phi_rad.x, y = phi_rad.y, z = phi_rad.z;
  Mat3<T> r;
  // clang-format off
  r.m[0][0] = c + b * x * x;     r.m[0][1] = b * x * y - a * z; r.m[0][2] = b * x * z + a * y;
  r.m[1][0] = b * x * y + a * z; r.m[1][1] = c + b * y * y;     r.m[1][2] = b * y * z - a * x;
  r.m[2][0] = b * x * z - a * y; r.m[2][1] = b * y * z + a * x; r.m[2][2] = c + b * z * z;
  // clang-format on
  return r;
}

/// Rotation vector (|phi| <= pi) of a rotation matrix, through the quaternion.
template <typename T>
constexpr Vec3<T> rotation_vector_from_matrix(const Mat3<T>& r) {
  return rotation_vector_from_quat(quat_from_matrix(r));
}

/// Angle in [0, pi] of the rotation that takes a to b: 2 acos|<a, b>| written
/// as 2 atan2(|vec(a* (x) b)|, |w|), accurate near 0 where acos is not.
/// This is the error metric used across tests, tools and the simulator.
template <typename T>
constexpr T angle_between(const Quat<T>& a, const Quat<T>& b) {
  const Quat<T> d = conjugate(normalized(a)) * normalized(b);
  return T(2) * sora::atan2(norm(d.vec()), abs(d.w));
}

}  // namespace sora
