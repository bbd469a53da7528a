// SPDX-License-Identifier: MIT
// sora::sim — the exp map in double precision, computed directly.
//
// The simulator's truth attitudes and its reference integrator use this
// rather than the core's quat_from_rotation_vector, so that they do not share
// the core's half-angle series (sora/half_angle.hpp) with the integrators they
// are used to judge. It shares only sora::sqrt and sora::sincos (1 ulp,
// bit-identical on every platform; see sora/scalar.hpp).
#pragma once

#include "sora/quat.hpp"
#include "sora/scalar.hpp"
#include "sora/vec3.hpp"

namespace sora::sim {

/// Unit quaternion of the rotation vector phi_rad (angle |phi|, axis
/// phi/|phi|): (cos(|phi|/2), sin(|phi|/2)/|phi| * phi), with sin and cos
/// from one sincos call. Accurate (a few ulps) for |phi| up to about 10^6 rad,
/// the range of sora::sincos's argument reduction. phi = 0 gives the
/// identity; a non-finite phi gives the identity too (callers check first).
constexpr Quat<double> exp_rotation_vector(const Vec3<double>& phi_rad) {
  const double theta_sq = squared_norm(phi_rad);
  if (!(theta_sq > 0.0) || !is_finite(theta_sq)) return Quat<double>::identity();
  const double theta = sora::sqrt(theta_sq);
  const SinCos<double> sc = sora::sincos(0.5 * theta);
  const double k = sc.sin / theta;
  return {sc.cos, k * phi_rad.x, k * phi_rad.y, k * phi_rad.z};
}

/// q / |q| by a true division (no Newton step); the identity for a zero or
/// non-finite q.
constexpr Quat<double> unit(const Quat<double>& q) {
  const double n_sq = squared_norm(q);
  if (!(n_sq > 0.0) || !is_finite(n_sq)) return Quat<double>::identity();
  const double n = sora::sqrt(n_sq);
  return {q.w / n, q.x / n, q.y / n, q.z / n};
}

}  // namespace sora::sim
