// sora — the SORA integrator (floating point).
//
// State: one unit quaternion (body -> reference). Each gyro sample is one
// rotation by the SORA vector phi = rate * dt, applied exactly with the exp
// map (sora/conventions.hpp, item 5). The per-sample path has no sqrt, no
// division and no trig call: cos(|phi|/2) and sin(|phi|/2)/|phi| come from
// |phi|^2 by a short series (sora/half_angle.hpp); only per-sample angles
// above sqrt(half_angle_series_limit_sq) (0.86 rad float, 0.49 rad double)
// take the general sqrt + sincos path.
//
// Renormalisation: after each product, q <- q (3 - |q|^2)/2, one Newton step
// towards 1/|q| from 1. A product of unit quaternions is off by O(eps), and
// the step leaves O(eps^2), so |q| stays within a few ulps of 1 indefinitely.
#pragma once

#include "sora/conventions.hpp"
#include "sora/half_angle.hpp"
#include "sora/quat.hpp"
#include "sora/status.hpp"
#include "sora/vec3.hpp"

namespace sora {

/// Largest per-sample angle |phi| (rad) an update accepts. Far above any real
/// gyro (a full turn per sample is already aliased); the limit keeps the
/// argument reduction of the general path accurate.
template <typename T>
inline constexpr T max_step_angle_rad = T(1024) * Constants<T>::pi;

template <typename T>
class SoraIntegrator {
  static_assert(is_float_scalar_v<T>, "SoraIntegrator<T> needs float or double");

 public:
  using Scalar = T;

  /// Starts at the identity attitude.
  constexpr SoraIntegrator() = default;

  /// Starts at q0 / |q0|; a zero or non-finite q0 starts at the identity.
  explicit constexpr SoraIntegrator(const Quat<T>& q0) : q_(normalized(q0)) {}

  /// Sets the attitude (normalised, as in the constructor).
  constexpr void reset(const Quat<T>& q0 = Quat<T>::identity()) { q_ = normalized(q0); }

  /// Current attitude, body -> reference, |q| = 1 within a few ulps.
  constexpr const Quat<T>& orientation() const { return q_; }

  /// Applies one gyro sample: body-frame rate (rad/s) held for dt_s seconds.
  /// Returns ok; invalid_argument for a NaN/Inf rate or a dt_s that is NaN,
  /// Inf or <= 0; out_of_range if |rate * dt| exceeds max_step_angle_rad.
  /// On any error the attitude is left unchanged.
  [[nodiscard]] constexpr Status update(const Vec3<T>& rate_rad_s, T dt_s) {
    return step(rate_rad_s, dt_s, Frame::body);
  }

  /// As update(), for a rate expressed in the reference frame.
  [[nodiscard]] constexpr Status update_reference(const Vec3<T>& rate_rad_s, T dt_s) {
    return step(rate_rad_s, dt_s, Frame::reference);
  }

  /// Applies one rotation vector phi_rad (rate * dt already formed, e.g. a
  /// sensor's delta-angle output) in the given frame. Returns ok;
  /// invalid_argument for a non-finite phi; out_of_range past
  /// max_step_angle_rad. On error the attitude is left unchanged.
  [[nodiscard]] constexpr Status apply_rotation_vector(const Vec3<T>& phi_rad, Frame frame) {
    if (!is_finite(phi_rad)) return Status::invalid_argument;
    const T theta_sq = squared_norm(phi_rad);
    constexpr T max_sq = max_step_angle_rad<T> * max_step_angle_rad<T>;
    if (!(theta_sq <= max_sq)) return Status::out_of_range;
    const HalfAngle<T> h = half_angle(theta_sq);
    const Quat<T> dq{h.cos_half, h.sin_half_over_theta * phi_rad.x,
                     h.sin_half_over_theta * phi_rad.y, h.sin_half_over_theta * phi_rad.z};
    const Quat<T> q = frame == Frame::body ? q_ * dq : dq * q_;
    q_ = (T(1.5) - T(0.5) * squared_norm(q)) * q;
    return Status::ok;
  }

 private:
  constexpr Status step(const Vec3<T>& rate_rad_s, T dt_s, Frame frame) {
    if (!(dt_s > T(0)) || !is_finite(dt_s) || !is_finite(rate_rad_s)) {
      return Status::invalid_argument;
    }
    const Vec3<T> phi_rad = dt_s * rate_rad_s;
    if (!is_finite(phi_rad)) return Status::out_of_range;  // finite * finite overflowed
    return apply_rotation_vector(phi_rad, frame);
  }

  Quat<T> q_ = Quat<T>::identity();
};

}  // namespace sora
