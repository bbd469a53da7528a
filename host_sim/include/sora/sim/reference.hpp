// SPDX-License-Identifier: MIT
// sora::sim — the double-precision reference integrator of the accuracy harness.
//
// Same method as the SORA integrator (one rotation exp(phi/2), phi = rate*dt,
// per sample, applied on the right), written independently of the core's
// implementation so that the harness does not measure SoraIntegrator<double>
// against itself: the exp map comes from sora::sincos of the angle
// (exp_map.hpp) instead of the core's half-angle series, and the product is
// renormalised by a true division instead of the core's Newton step. Each
// step is exact to a few ulps (~1e-16 rad), so over 10^6 samples its own
// error stays ~1e-13 rad, far below anything it is used to judge.
#pragma once

#include "sora/quat.hpp"
#include "sora/sim/exp_map.hpp"
#include "sora/status.hpp"
#include "sora/vec3.hpp"

namespace sora::sim {

class ReferenceIntegrator {
 public:
  /// Starts at q0 / |q0| (identity for a zero or non-finite q0).
  explicit constexpr ReferenceIntegrator(const Quat<double>& q0 = Quat<double>::identity())
      : q_(unit(q0)) {}

  /// Current attitude, body -> reference, unit.
  constexpr const Quat<double>& orientation() const { return q_; }

  /// q <- unit(q (x) exp(phi/2)). Returns ok; invalid_argument (attitude
  /// unchanged) for a non-finite phi.
  [[nodiscard]] constexpr Status apply_rotation_vector(const Vec3<double>& phi_rad) {
    if (!is_finite(phi_rad)) return Status::invalid_argument;
    q_ = unit(q_ * exp_rotation_vector(phi_rad));
    return Status::ok;
  }

  /// One body-rate sample (rad/s) held for dt_s: phi = rate * dt. Returns ok;
  /// invalid_argument (attitude unchanged) for a non-finite rate or a dt_s
  /// that is not finite and > 0.
  [[nodiscard]] constexpr Status update(const Vec3<double>& rate_rad_s, double dt_s) {
    if (!(dt_s > 0.0) || !is_finite(dt_s) || !is_finite(rate_rad_s)) {
      return Status::invalid_argument;
    }
    return apply_rotation_vector(dt_s * rate_rad_s);
  }

 private:
  Quat<double> q_;
};

}  // namespace sora::sim
