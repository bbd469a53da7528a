// SPDX-License-Identifier: MIT
// sora::sim — coning drift of an integrator: classical coning (sora/sim/
// motion.hpp's Coning), ideal point samples, error angle after a given time.
//
// Every integrator here integrates the interval between its two newest
// samples (ConingIntegrator's timing), so after the samples at t_0 .. t_N its
// attitude is compared with the truth at t_N = N h. Header-only, no I/O.
#pragma once

#include <cstdint>
#include <type_traits>

#include "sora/coning_integrator.hpp"
#include "sora/fixed/fixed_scale.hpp"
#include "sora/fixed/q.hpp"
#include "sora/integrator.hpp"
#include "sora/rotation.hpp"
#include "sora/sim/motion.hpp"

namespace sora::sim {

/// The strapdown baseline for rate samples: trapezoid increments
/// dtheta_k = h (w_{k-1} + w_k)/2 and the classic two-increment coning
/// correction phi = dtheta_k + (1/12) dtheta_{k-1} x dtheta_k (Miller 1983;
/// Savage 1998, sec. 7.1.1), applied with SORA's exact exp map.
template <typename T>
class TrapezoidConingBaseline {
 public:
  using Scalar = T;
  template <typename U>
  void reset_to(const Quat<U>& q0) {
    base_.reset_to(q0);
    have_sample_ = have_increment_ = false;
  }
  /// Replaces the attitude, keeping the previous sample and increment.
  void set_orientation(const Quat<T>& q) { base_.reset(q); }
  [[nodiscard]] Status update(const Vec3<T>& rate_rad_s, T dt_s) {
    if (have_sample_) {
      const Vec3<T> dtheta = (T(0.5) * dt_s) * (previous_ + rate_rad_s);
      Vec3<T> phi = dtheta;
      if (have_increment_) phi = phi + (T(1) / T(12)) * cross(previous_increment_, dtheta);
      const Status s = base_.apply_rotation_vector(phi, Frame::body);
      if (s != Status::ok) return s;
      previous_increment_ = dtheta;
      have_increment_ = true;
    }
    previous_ = rate_rad_s;
    have_sample_ = true;
    return Status::ok;
  }
  template <typename U>
  Quat<U> orientation_as() const {
    return base_.template orientation_as<U>();
  }

 private:
  SoraIntegrator<T> base_{};
  Vec3<T> previous_{};
  Vec3<T> previous_increment_{};
  bool have_sample_ = false;
  bool have_increment_ = false;
};

/// Classical coning of half-angle alpha at f Hz, sampled at `rate_hz`.
struct ConingCase {
  double half_angle_rad = 1.0 * deg_to_rad;
  double coning_hz = 10.0;
  double sample_rate_hz = 1000.0;
  double duration_s = 1.0;
};

namespace detail {

// The measurement every entry below shares: the case's cone sampled at
// spacing h from -3h to n h, each true rate handed to feed(rate) (which
// passes it on in the integrator's input form and returns its Status);
// restart() sets the attitude to the identity after the sample at t = 0.
// Returns the error angle against the truth at n h divided by n h, or -1
// if any update fails. Priming with the samples at -3h .. 0 first means
// the figure is the drift of the steady state, not the one-off error of the
// start-up rules (which is O(h^3) for the first, 2-point interval;
// tests/coning_test.cpp checks it).
template <typename Integrator, typename Feed, typename Restart>
double coning_drift_run(Integrator& integrator, const ConingCase& c, double h, Feed feed,
                        Restart restart) {
  const Coning cone{c.half_angle_rad, 2.0 * Constants<double>::pi * c.coning_hz,
                    Quat<double>::identity()};
  const auto n = static_cast<std::uint64_t>(c.duration_s * c.sample_rate_hz + 0.5);
  for (int k = -3; k <= static_cast<int>(n); ++k) {
    if (feed(cone.rate_at(static_cast<double>(k) * h)) != Status::ok) return -1.0;
    if (k == 0) restart();
  }
  const double t_end = static_cast<double>(n) * h;
  return angle_between(integrator.template orientation_as<double>(), cone.attitude_at(t_end)) /
         t_end;
}

}  // namespace detail

/// Error angle (rad) of `integrator` (update(rate, dt), set_orientation, orientation_as)
/// against the closed-form truth after duration_s, divided by duration_s:
/// the drift rate in rad/s. Samples and dt are formed in double and cast to
/// the integrator's scalar, as a gyro driver would hand them over.
template <typename Integrator, typename T = typename Integrator::Scalar>
double coning_drift_rad_s(Integrator& integrator, const ConingCase& c) {
  const double h = 1.0 / c.sample_rate_hz;
  integrator.reset_to(Quat<double>::identity());
  return detail::coning_drift_run(
      integrator, c, h,
      [&](const Vec3<double>& w) { return integrator.update(vec3_cast<T>(w), static_cast<T>(h)); },
      [&] { integrator.set_orientation(Quat<T>::identity()); });
}

/// Raw counts of a rate: round(rate / lsb) per axis, clamped to int16.
inline Vec3<std::int16_t> counts_of(const Vec3<double>& rate_rad_s, double lsb_rad_s) {
  auto c = [&](double v) {
    const double x = v / lsb_rad_s;
    const double r = x >= 0.0 ? x + 0.5 : x - 0.5;
    if (r >= 32767.0) return std::int16_t{32767};
    if (r <= -32768.0) return std::int16_t{-32768};
    return static_cast<std::int16_t>(r);
  };
  return {c(rate_rad_s.x), c(rate_rad_s.y), c(rate_rad_s.z)};
}

/// As coning_drift_rad_s, through the raw path: the rates quantised to
/// counts of lsb_rad_s, the scale k = lsb * h (make_raw_scale), primed the
/// same way. The drift includes the quantisation, identical for every
/// integrator fed the same case, so two integrators' figures differ only by
/// their arithmetic.
template <typename Integrator>
double coning_drift_raw_rad_s(Integrator& integrator, const ConingCase& c, double lsb_rad_s) {
  const double h = 1.0 / c.sample_rate_hz;
  integrator.reset_to(Quat<double>::identity());
  if (integrator.set_raw_scale(Integrator::make_raw_scale(lsb_rad_s * h)) != Status::ok)
    return -1.0;
  return detail::coning_drift_run(
      integrator, c, h,
      [&](const Vec3<double>& w) { return integrator.update_raw(counts_of(w, lsb_rad_s)); },
      [&] { integrator.set_orientation_to(Quat<double>::identity()); });
}

/// As coning_drift_rad_s, with every rate rounded to Q<int32, F> rad/s and
/// the spacing rounded to a FixedScale: the fixed-point rate path's input.
/// An integrator whose Scalar is Q2_30 gets those words (update(Q rate,
/// FixedScale dt)); any other gets exactly the same values converted to
/// its scalar (the Q words and dt's FixedScale value are exact in double),
/// so the figures of two integrators differ only by their arithmetic.
template <int F, typename Integrator>
double coning_drift_q_rate_rad_s(Integrator& integrator, const ConingCase& c) {
  using Rate = Q<std::int32_t, F>;
  const FixedScale dt = FixedScale::from_double(1.0 / c.sample_rate_hz);
  const double dt_exact = dt.to_double();
  integrator.reset_to(Quat<double>::identity());
  return detail::coning_drift_run(
      integrator, c, dt_exact,
      [&](const Vec3<double>& w) {
        const Vec3<Rate> wq = vec3_cast<Rate>(w);
        if constexpr (std::is_same_v<typename Integrator::Scalar, Q2_30>) {
          return integrator.update(wq, dt);
        } else {
          using T = typename Integrator::Scalar;
          return integrator.update(vec3_cast<T>(vec3_cast<double>(wq)), static_cast<T>(dt_exact));
        }
      },
      [&] { integrator.set_orientation_to(Quat<double>::identity()); });
}

}  // namespace sora::sim
