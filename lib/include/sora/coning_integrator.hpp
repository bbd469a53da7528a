// SPDX-License-Identifier: MIT
// sora — the higher-order SORA step from rate samples (floating point).
//
// ConingIntegrator<T, Order> keeps the Order newest gyro samples and, per
// sample, integrates the interval between the two newest: the rotation
// vector phi of a polynomial through all Order samples plus the second-order
// commutation (Bortz) term, from sora/coning_rule.hpp, then SORA's exact
// exp-map step, SoraIntegrator<T>::apply_rotation_vector (the same code, not
// a copy). Derivation, coefficients and drift tables: docs/coning.md.
//
//   Order 1  SORA itself: the older sample held over the interval.
//   Order 2  linear: trapezoid + (h^2/12) w_0 x w_1.
//   Order 3  quadratic through the 3 newest samples.
//   Order 4  cubic through the 4 newest: coning drift ~ (Omega h)^4 instead
//            of ~ (Omega h)^2 (400x less at 10 Hz coning and 1 kHz).
//
// Timing: after the sample taken at t_k, orientation() is the attitude at
// t_k. (SoraIntegrator<T> holds a sample forward, so after the sample at
// t_k it reports t_k + dt; the two differ by one sample of latency.) The
// first sample after construction, reset() or mark_gap() only starts the
// history: nothing is integrated.
//
// Fewer samples than the order needs: the rule uses the samples it has, so
// the order ramps 2, 3, .. up to Order after a start. A changed spacing
// (update() with a dt_s different from the previous one, bit for bit) keeps
// only the previous sample, so the interval is integrated with the 2-point
// rule at its true length, and the order ramps up again: no weight ever
// assumes a spacing the samples did not have. A gap of unknown length:
// call mark_gap(); the next sample restarts the history, and the gap is not
// integrated (the attitude is held; nothing pretends to know the motion).
// A dropped sample of known length: update() with the actual spacing (2 dt).
//
// Cost per update (Order 4, on top of the single-sample step): 9 vector
// subtractions and 48 multiplies (2 cross products among them; order 3:
// 36, order 2: 21, order 1: 3), measured in docs/benchmark.md; state:
// Order samples, the scale and a count.
#pragma once

#include "sora/detail/require_cxx17.hpp"  // first: a clear error below C++17

#include <cstddef>
#include <cstdint>

#include "sora/coning_rule.hpp"
#include "sora/integrator.hpp"
#include "sora/quat.hpp"
#include "sora/status.hpp"
#include "sora/vec3.hpp"

namespace sora {

template <typename T, int Order>
class ConingIntegrator {
  static_assert(Order >= 1 && Order <= 4, "ConingIntegrator: Order is 1, 2, 3 or 4");

 public:
  // The members below are the integrator contract (sora/integrator_contract.hpp,
  // which states units and every status once); comments here add what is
  // particular to this integrator.
  using Scalar = T;
  using Dt = T;
  static constexpr int order = Order;
  using RawScale = typename SoraIntegrator<T>::RawScale;
  /// As SoraIntegrator<T>, for the interval's rotation vector.
  static constexpr double max_step_angle_rad = SoraIntegrator<T>::max_step_angle_rad;
  static constexpr double series_limit_sq_rad2 = SoraIntegrator<T>::series_limit_sq_rad2;

  /// Starts at the identity attitude with an empty history.
  constexpr ConingIntegrator() = default;
  explicit constexpr ConingIntegrator(const Quat<T>& q0) : base_(q0) {}

  /// Sets the attitude (as SoraIntegrator::reset) and empties the history.
  constexpr void reset(const Quat<T>& q0 = Quat<T>::identity()) {
    base_.reset(q0);
    mark_gap();
  }
  template <typename U>
  constexpr void reset_to(const Quat<U>& q0) {
    reset(quat_cast<T>(q0));
  }

  /// Replaces the attitude (normalised) at the newest sample's time and
  /// keeps the history: the samples are still valid, so the next interval
  /// keeps the full order (for a filter that corrects the attitude, or to
  /// start from a known attitude with the history already primed).
  constexpr void set_orientation(const Quat<T>& q) { base_.reset(q); }
  template <typename U>
  constexpr void set_orientation_to(const Quat<U>& q) {
    base_.reset(quat_cast<T>(q));
  }

  /// Attitude at the newest sample's time, body -> reference.
  constexpr const Quat<T>& orientation() const { return base_.orientation(); }
  template <typename U>
  constexpr Quat<U> orientation_as() const {
    return base_.template orientation_as<U>();
  }

  /// Samples in the history: 0 .. Order - 1 (0 .. 1 for Order 1); the next
  /// interval uses min(history_size() + 1, Order) points.
  constexpr int history_size() const { return count_; }

  /// Forgets the history: the next sample starts a new one and the time
  /// since the last sample is not integrated (see the file comment).
  constexpr void mark_gap() {
    count_ = 0;
    mode_ = Mode::none;
  }

  static constexpr RawScale make_raw_scale(double rad_per_lsb) {
    return SoraIntegrator<T>::make_raw_scale(rad_per_lsb);
  }
  static constexpr RawScale make_raw_scale(FixedScale k) {
    return SoraIntegrator<T>::make_raw_scale(k);
  }
  /// As SoraIntegrator::set_raw_scale. A new scale restarts the history
  /// of raw samples (their spacing changed).
  [[nodiscard]] constexpr Status set_raw_scale(T rad_per_lsb) {
    const Status s = base_.set_raw_scale(rad_per_lsb);
    if (s == Status::ok && mode_ == Mode::raw) keep_newest_only();
    return s;
  }
  /// As above, with a scale from make_raw_scale(). The interval's rotation
  /// vector is formed from a combination of several samples, so this path
  /// uses k = hi + lo rounded to T, not the exact split.
  [[nodiscard]] constexpr Status set_raw_scale(const RawScale& k) {
    const Status s = base_.set_raw_scale(k);
    if (s == Status::ok && mode_ == Mode::raw) keep_newest_only();
    return s;
  }
  constexpr RawScale raw_scale() const { return base_.raw_scale(); }

  /// One body-frame rate sample (rad/s) taken dt_s after the previous one.
  /// Returns ok; invalid_argument for a non-finite rate or a dt_s that is
  /// NaN, Inf or <= 0; out_of_range if the interval's rotation exceeds
  /// max_step_angle_rad or overflows. On any error nothing changes (the
  /// sample is not stored either).
  [[nodiscard]] constexpr Status update(const Vec3<T>& rate_rad_s, T dt_s) {
    return update_in(rate_rad_s, dt_s, Frame::body);
  }
  /// As update(), for a rate expressed in the reference frame (q' = 1/2 w q,
  /// sora/conventions.hpp). The interval's rotation vector composes on the
  /// left, and its commutation term changes sign: phi_ref = int w dt -
  /// 1/2 int theta x w dt (docs/coning.md). Switching between body and
  /// reference samples restarts the history (they are different signals).
  [[nodiscard]] constexpr Status update_reference(const Vec3<T>& rate_rad_s, T dt_s) {
    return update_in(rate_rad_s, dt_s, Frame::reference);
  }

  /// Fast path: one raw 16-bit body-frame sample, spacing and scale from
  /// set_raw_scale(). Returns as SoraIntegrator::update_raw: ok;
  /// failed_precondition without a scale (nothing changes); out_of_range
  /// (nothing changes); data_loss when the new sample is clipped at a rail
  /// (still used, counted in clipped_samples()).
  [[nodiscard]] constexpr Status update_raw(const Vec3<std::int16_t>& raw) {
    return update_raw_in(raw, Frame::body);
  }
  /// As update_raw(), for counts of a reference-frame rate.
  [[nodiscard]] constexpr Status update_raw_reference(const Vec3<std::int16_t>& raw) {
    return update_raw_in(raw, Frame::reference);
  }

  constexpr std::uint32_t clipped_samples() const { return clipped_samples_; }

 private:
  enum class Mode : std::uint8_t { none, rate, raw };

  constexpr Status update_in(const Vec3<T>& rate_rad_s, T dt_s, Frame frame) {
    if (!(dt_s > T(0)) || !is_finite(dt_s) || !is_finite(rate_rad_s)) {
      return Status::invalid_argument;
    }
    const std::uint8_t saved_count = count_;
    if (mode_ != Mode::rate || frame != frame_) {
      count_ = 0;  // a new stream: raw counts are not rates, body rates not reference rates
    } else if (!detail::exactly_equal(dt_s, scale_)) {
      keep_newest_only();
    }
    const Status s = step(rate_rad_s, dt_s, frame);
    if (s == Status::ok) {
      mode_ = Mode::rate;
      frame_ = frame;
    } else {
      count_ = saved_count;  // step() moves no stored sample on error
    }
    return s;
  }

  constexpr Status update_raw_in(const Vec3<std::int16_t>& raw, Frame frame) {
    const T k = base_.raw_scale_rounded();  // one T: see set_raw_scale(const RawScale&)
    if (!(k > T(0))) return Status::failed_precondition;
    const std::uint8_t saved_count = count_;
    if (mode_ != Mode::raw || frame != frame_) count_ = 0;
    const Status s =
        step({static_cast<T>(raw.x), static_cast<T>(raw.y), static_cast<T>(raw.z)}, k, frame);
    if (s != Status::ok) {
      count_ = saved_count;
      return s;
    }
    mode_ = Mode::raw;
    frame_ = frame;
    if (is_clipped_sample(raw.x) || is_clipped_sample(raw.y) || is_clipped_sample(raw.z)) {
      ++clipped_samples_;
      return Status::data_loss;
    }
    return Status::ok;
  }

  // History layout: the count_ stored samples sit right-aligned just below
  // the last slot, samples_[kNew - count_ .. kNew - 1], oldest first;
  // samples_[kNew] is scratch for the incoming sample. The window of a step
  // is then the contiguous samples_[kNew - count_ .. kNew] with nothing
  // copied, a smaller history is a shorter view of the same array, and a
  // failed step leaves every stored sample where it was.
  static constexpr int kNew = Order > 1 ? Order - 1 : 1;

  constexpr void keep_newest_only() {
    if (count_ > 0) count_ = 1;  // the newest is already at kNew - 1
  }

  // v: the new sample in "per scale" units (rad/s with scale = dt, or
  // counts with scale = k).
  constexpr Status step(const Vec3<T>& v, T scale, Frame frame) {
    if constexpr (Order == 1) {
      // SORA: the older sample held over the interval.
      if (count_ > 0) {
        SORA_TRY(apply(rule(&samples_[0], 1, scale, frame), frame));
      }
      samples_[0] = v;
      count_ = 1;
    } else {
      samples_[kNew] = v;
      if (count_ > 0) {
        SORA_TRY(apply(rule(&samples_[kNew - count_], count_ + 1, scale, frame), frame));
      }
      for (int i = 0; i < kNew; ++i) samples_[i] = samples_[i + 1];
      if (count_ < kNew) ++count_;
    }
    scale_ = scale;
    return Status::ok;
  }

  // The rotation vector of the window w[0 .. n-1]. Body frame: the rule as
  // it stands (the steady state, n = Order, unrolled). Reference frame: the
  // rule on the negated samples, negated, which keeps the linear part and
  // flips the commutation term (it is bilinear in the samples).
  static constexpr Vec3<T> rule(const Vec3<T>* w, int n, T scale, Frame frame) {
    if (frame == Frame::body) return window_rule(w, n, scale);
    Vec3<T> negated[static_cast<std::size_t>(Order > 1 ? Order : 1)] = {};
    for (int i = 0; i < n; ++i) negated[i] = -w[i];
    return -window_rule(negated, n, scale);
  }
  // The n-point rule, n <= Order (only rules that fit the array exist here).
  static constexpr Vec3<T> window_rule(const Vec3<T>* w, int n, T scale) {
    if constexpr (Order >= 4) {
      if (n == 4) return coning_rotation_vector_n<4>(w, scale);
    }
    if constexpr (Order >= 3) {
      if (n == 3) return coning_rotation_vector_n<3>(w, scale);
    }
    if constexpr (Order >= 2) {
      if (n == 2) return coning_rotation_vector_n<2>(w, scale);
    }
    return coning_rotation_vector_n<1>(w, scale);
  }

  constexpr Status apply(const Vec3<T>& phi, Frame frame) {
    if (!is_finite(phi)) return Status::out_of_range;
    return base_.apply_rotation_vector(phi, frame);
  }

  SoraIntegrator<T> base_{};
  Vec3<T> samples_[static_cast<std::size_t>(kNew) + 1] = {};  ///< see kNew
  T scale_ = T(0);                                            ///< spacing of samples_
  std::uint8_t count_ = 0;
  Mode mode_ = Mode::none;
  Frame frame_ = Frame::body;
  std::uint32_t clipped_samples_ = 0;
};

}  // namespace sora
