// SPDX-License-Identifier: MIT
// sora — the SORA integrator (floating point).
//
// State: one unit quaternion (body -> reference). Each gyro sample is one
// rotation by the SORA vector phi = rate * dt, applied exactly with the exp
// map (sora/conventions.hpp, item 5). The per-sample path has no sqrt, no
// division and no trig call: cos(|phi|/2) and sin(|phi|/2)/|phi| come from
// |phi|^2 by a short series (sora/half_angle.hpp), three terms for float;
// only per-sample angles above sqrt(series_limit_sq_rad2) (0.334 rad float,
// 0.47 rad double) take the general path, out of line (half_angle: a longer
// series, or sqrt + sincos).
//
// The step is written as an increment, q <- q + q (x) (-a, s phi) with
// a = 1 - cos(|phi|/2) and s = sin(|phi|/2)/|phi| (sora/half_angle.hpp), not
// as q (x) (cos, s phi): cos(|phi|/2) of a real gyro sample is 1 - a few ulps,
// and the rounding of q_i * cos, nearly the same from one sample to the next,
// accumulates instead of averaging out (measured by tools/accuracy: 2.8e-3 rad
// after 10^6 float samples in the product form).
//
// Renormalisation: each step also multiplies q by 1 + (1 - |q|^2)/2, one
// Newton step towards 1/|q| from 1. On the series path it is folded into the
// scalar part of the increment: q <- q + q (x) ((1 - |q|^2)/2 - a, s phi)
// (step_with). The state a step starts from is off unit by O(eps); the
// Newton step leaves O(eps^2), so after each step |q| is off unit by that
// step's own rounding, a few ulps, indefinitely. Folding saves a rounding of
// every component per step as well as the operations: measured by
// tools/accuracy, float32 on the varied run 6.2e-5 -> 4.4e-5 rad, after 1000
// constant-rate turns 1.1e-4 -> 1.0e-5 rad (docs/accuracy.md).
// Folded, the correction n is multiplied by cos(|phi|/2): |q (x) (c + n, s
// phi)|^2 = |q|^2 (1 + 2 c n + ..), so a norm error e becomes e (1 - c).
// That contracts for the series' c > 0.98, but not near |phi| = pi, and for
// c < 0 (|phi| in (pi, 3 pi) mod 4 pi) it grows every step until q is 0 or
// NaN. The general path therefore steps first and renormalises the result
// separately (step_then_renormalise), as the fixed integrator does after a
// table step.
//
// Per-sample checks: update() tests dt > 0 and |phi|^2 against the series
// limit (two compares cover every validation: a NaN or Inf input fails the
// second); the raw path tests one flag, set by set_raw_scale() when every
// int16 count triple is proven to give a phi within the series. The rest
// (errors, large angles) is out of line.
#pragma once

#include "sora/detail/require_cxx17.hpp"  // first: a clear error below C++17

#include <cstdint>
#include <limits>
#include <type_traits>

#include "sora/conventions.hpp"
#include "sora/detail/compiler.hpp"
#include "sora/fixed/fixed_scale.hpp"
#include "sora/half_angle.hpp"
#include "sora/integrator_contract.hpp"
#include "sora/quat.hpp"
#include "sora/status.hpp"
#include "sora/vec3.hpp"

namespace sora {

/// True for a raw 16-bit gyro value at a rail (+32767 or -32768): the sensor
/// clipped, so the true rate was at or beyond full scale.
constexpr bool is_clipped_sample(std::int16_t raw) {
  return raw == INT16_MAX || raw == INT16_MIN;
}

template <typename T>
class SoraIntegrator {
  static_assert(is_float_scalar_v<T>, "SoraIntegrator<T> needs float or double");

 public:
  // The members below are the integrator contract (sora/integrator_contract.hpp,
  // which states units and every status once); comments here add what is
  // particular to this integrator.
  using Scalar = T;
  using Dt = T;

  /// Starts at the identity attitude.
  constexpr SoraIntegrator() = default;

  /// Starts at q0 / |q0|; a zero or non-finite q0 starts at the identity. A
  /// q0 already unit within the state's own tolerance (| |q0|^2 - 1 | <=
  /// 4 eps, which every orientation() meets) is kept bit for bit, so an
  /// attitude read back continues the same trajectory exactly.
  explicit constexpr SoraIntegrator(const Quat<T>& q0) : q_(unit_or_normalized(q0)) {}

  /// Sets the attitude (as in the constructor).
  constexpr void reset(const Quat<T>& q0 = Quat<T>::identity()) { q_ = unit_or_normalized(q0); }

  /// Sets the attitude from a quaternion of any scalar type (normalised in T).
  template <typename U>
  constexpr void reset_to(const Quat<U>& q0) {
    reset(quat_cast<T>(q0));
  }

  /// Current attitude, body -> reference, |q| = 1 within a few ulps.
  constexpr const Quat<T>& orientation() const { return q_; }

  /// The attitude converted to another floating-point type.
  template <typename U>
  constexpr Quat<U> orientation_as() const {
    return quat_cast<U>(q_);
  }

  /// The raw path's scale k, held as hi + lo: hi has at most digits - 15
  /// significant bits, so hi * counts is exact for every int16 count, and
  /// lo carries the rest. phi = hi * counts + lo * counts is then rounded
  /// once, and k itself is held to ~2^-33 (float) instead of 2^-24: float's
  /// rounding of k alone would be a scale error of up to 6e-8, 4e-4 rad
  /// after 1000 turns (measured by tools/accuracy, docs/accuracy.md).
  struct RawScale {
    T hi;
    T lo;
  };

  /// Smallest raw-path scale (rad per LSB) set_raw_scale() accepts: 2^digits
  /// times the smallest normal T (2^-969 double, 2^-102 float), so that hi
  /// and every hi * counts are exact (no bit falls below the subnormals) and
  /// the split below never needs a scale factor beyond the range of double.
  static constexpr T min_raw_scale =
      std::numeric_limits<T>::min() * detail::pow2<T>(std::numeric_limits<T>::digits);

  /// The RawScale of k rad per LSB given in double (config time; on a core
  /// without a double FPU this is a soft-float call, never per sample). A k
  /// that set_raw_scale() refuses (<= 0, NaN, Inf, below min_raw_scale or
  /// beyond T's range) gives a RawScale it refuses too (invalid_argument).
  /// hi is k rounded to nearest (ties up) to kScaleHiBits bits.
  static constexpr RawScale make_raw_scale(double rad_per_lsb) {
    const double hi = detail_round_to_bits(rad_per_lsb, kScaleHiBits);
    return {static_cast<T>(hi), static_cast<T>(rad_per_lsb - hi)};
  }

  /// The RawScale of k = mantissa 2^-shift exactly, with integer and T
  /// operations only (the firmware pipeline's form: no soft double on a
  /// single-precision or FPU-less core). hi + lo == k exactly: hi takes the
  /// top kScaleHiBits bits of the 31-bit mantissa (truncated: the rest goes
  /// to lo, which needs at most 31 - kScaleHiBits < digits bits, so both are
  /// exact and their sum is k) and lo the remaining bits. {0, 0} (which
  /// set_raw_scale() refuses) for an invalid k or one whose powers of two
  /// leave T's normal range.
  static constexpr RawScale make_raw_scale(FixedScale k) {
    constexpr int lo_bits = kScaleHiBits < 31 ? 31 - kScaleHiBits : 0;
    constexpr int max_e = std::numeric_limits<T>::max_exponent - 1;  // 127, 1023
    constexpr int min_e = std::numeric_limits<T>::min_exponent - 1;  // -126, -1022
    if (!k.valid() || lo_bits - k.shift < min_e || lo_bits - k.shift > max_e || -k.shift < min_e) {
      return {T(0), T(0)};
    }
    const std::uint32_t hi_m = k.mantissa >> lo_bits;
    const std::uint32_t lo_m = k.mantissa & ((std::uint32_t{1} << lo_bits) - 1u);
    return {static_cast<T>(hi_m) * detail::pow2<T>(lo_bits - k.shift),
            static_cast<T>(lo_m) * detail::pow2<T>(-k.shift)};
  }

  /// Largest per-sample angle |phi| (rad) an update accepts (contract).
  static constexpr double max_step_angle_rad = sora::max_step_angle_rad;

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
    const T theta_sq = squared_norm(phi_rad);
    // False for NaN and Inf (a non-finite phi, or squares that overflowed):
    // those, and angles past the series, go to the general path.
    if (theta_sq <= kStepSeriesLimitSq) {
      step_series(phi_rad, theta_sq, frame);
      return Status::ok;
    }
    return apply_general(phi_rad, theta_sq, frame);
  }

  /// Sets the fast path's scale k = (rad/s per LSB) * dt_s in rad per LSB, so
  /// that a raw sample's rotation vector is phi = k * raw (one rounding, not
  /// two as in (raw * lsb) * dt). Returns ok, or invalid_argument (k kept)
  /// for k NaN, Inf or below min_raw_scale (so also for k <= 0).
  [[nodiscard]] constexpr Status set_raw_scale(T rad_per_lsb) {
    if (!(rad_per_lsb >= min_raw_scale) || !is_finite(rad_per_lsb)) return Status::invalid_argument;
    // The split of a T is exact: hi + lo == rad_per_lsb.
    const T hi = detail_round_to_bits(rad_per_lsb, kScaleHiBits);
    return set_raw_scale(RawScale{hi, rad_per_lsb - hi});
  }
  /// As above with a scale from make_raw_scale() (more precise than one T).
  /// invalid_argument (scale kept) unless hi >= min_raw_scale and both parts
  /// are finite.
  [[nodiscard]] constexpr Status set_raw_scale(const RawScale& k) {
    if (!(k.hi >= min_raw_scale) || !is_finite(k.hi) || !is_finite(k.lo))
      return Status::invalid_argument;
    raw_scale_ = k;
    raw_series_only_ = raw_scale_in_series_range(k);
    return Status::ok;
  }
  /// The scale in use, {0, 0} until one is set.
  constexpr RawScale raw_scale() const { return raw_scale_; }
  /// k = hi + lo rounded to one T (0 until a scale is set): the form the
  /// coning integrator's window rule multiplies by.
  constexpr T raw_scale_rounded() const { return raw_scale_.hi + raw_scale_.lo; }

  /// Fast path: one raw 16-bit gyro sample (body frame) with the scale from
  /// set_raw_scale(). Returns ok; failed_precondition (no scale set, state
  /// unchanged); out_of_range (state unchanged) when |k * raw| exceeds
  /// max_step_angle_rad or overflows T; or data_loss when a component sits
  /// at a rail (+32767 or -32768: the sensor clipped): that sample is still
  /// integrated, as the best value there is, and counted in clipped_samples().
  [[nodiscard]] constexpr Status update_raw(const Vec3<std::int16_t>& raw) {
    return step_raw(raw, Frame::body);
  }
  [[nodiscard]] constexpr Status update_raw_reference(const Vec3<std::int16_t>& raw) {
    return step_raw(raw, Frame::reference);
  }

  /// Raw samples that were clipped at a rail (see update_raw). Wraps at 2^32.
  constexpr std::uint32_t clipped_samples() const { return clipped_samples_; }

 private:
  static constexpr Quat<T> unit_or_normalized(const Quat<T>& q0) {
    const T n2 = squared_norm(q0);
    constexpr T tol = T(4) * Constants<T>::eps;
    if (n2 - T(1) <= tol && T(1) - n2 <= tol) return q0;  // false for NaN
    return normalized(q0);
  }

  // The per-sample series of the step: three terms for float (powers of
  // theta^2 up to theta^4; the first omitted cosine term, theta^6/46080, is
  // at most eps/4 up to theta = 0.334 rad, ten times 2000 deg/s at 1 kHz),
  // six for double (as half_angle_series: up to 0.47 rad). Larger per-sample
  // angles take apply_general (sqrt + sincos, or half_angle's longer series).
  static constexpr int kStepSeriesTerms =
      std::is_same_v<T, float> ? 3 : detail::half_angle_terms<T>;

  // The series limit in T, the per-sample compare's own constant.
  static constexpr T kStepSeriesLimitSq = detail::series_theta_sq_limit<T, kStepSeriesTerms>();

 public:
  /// |phi|^2 (rad^2) up to which a step costs no sqrt, division or trig
  /// call: 0.1116 for float (0.334 rad), 0.22 for double (0.47 rad).
  static constexpr double series_limit_sq_rad2 = static_cast<double>(kStepSeriesLimitSq);

 private:
  // The whole per-sample step for 0 <= theta_sq <= kStepSeriesLimitSq
  // (theta_sq = |phi|^2 as rounded by squared_norm): no check, no call.
  SORA_DETAIL_ALWAYS_INLINE constexpr void step_series(const Vec3<T>& phi, T theta_sq,
                                                       Frame frame) {
    const HalfAngle<T> h = half_angle_series_n<T, kStepSeriesTerms>(theta_sq);
    step_with(h.one_minus_cos_half, h.sin_half_over_theta, phi, frame);
  }

  // q <- q + q (x) (n - a, s phi), or (n - a, s phi) (x) q in the reference
  // frame, with n = (1 - |q|^2)/2: the exp-map step of the file comment with
  // the Newton renormalisation of the state folded into the scalar part.
  // (1 + n) q (x) (1 - a, s phi) differs from q + q (x) (n - a, s phi) by
  // n q (x) (-a, s phi), far below an ulp for an n of a few ulps. n is
  // formed as 1/2 - |q|^2/2: both steps exact (|q|^2 is near 1), so with or
  // without FMA contraction it is the same number.
  SORA_DETAIL_ALWAYS_INLINE constexpr void step_with(T a, T s, const Vec3<T>& phi, Frame frame) {
    const Quat<T> q = q_;
    const T n = T(0.5) - T(0.5) * squared_norm(q);
    const Quat<T> d{n - a, s * phi.x, s * phi.y, s * phi.z};
    q_ = q + (frame == Frame::body ? q * d : d * q);
  }

  // Everything apply_rotation_vector does not do inline: non-finite input,
  // the step-angle limit, and angles past the series (out of line, so the
  // per-sample path stays one compare and a branch).
  SORA_DETAIL_NOINLINE constexpr Status apply_general(const Vec3<T>& phi, T theta_sq, Frame frame) {
    if (!is_finite(phi)) return Status::invalid_argument;
    // 1024 pi in T is T(1024) * pi rounded: a power of two times T's pi.
    constexpr T max_t = static_cast<T>(max_step_angle_rad);
    constexpr T max_sq = max_t * max_t;
    if (!(theta_sq <= max_sq)) return Status::out_of_range;
    const HalfAngle<T> h = half_angle(theta_sq);
    step_then_renormalise(h.one_minus_cos_half, h.sin_half_over_theta, phi, frame);
    return Status::ok;
  }

  // The general path's step: q1 = q + q (x) (-a, s phi), then the Newton
  // step q1 (1 + n1), n1 = (1 - |q1|^2)/2, unscaled by cos(|phi|/2) (see the
  // file comment). |q1|^2 is off unit by the state's few ulps plus this
  // step's roundings, so the Newton step leaves O(eps^2) plus the final
  // rounding of q1 + n1 q1: a few ulps after every step, for any angle.
  constexpr void step_then_renormalise(T a, T s, const Vec3<T>& phi, Frame frame) {
    const Quat<T> q = q_;
    const Quat<T> d{-a, s * phi.x, s * phi.y, s * phi.z};
    const Quat<T> q1 = q + (frame == Frame::body ? q * d : d * q);
    const T n1 = T(0.5) - T(0.5) * squared_norm(q1);
    q_ = q1 + n1 * q1;
  }

  constexpr Status step(const Vec3<T>& rate_rad_s, T dt_s, Frame frame) {
    const Vec3<T> phi_rad = dt_s * rate_rad_s;
    const T theta_sq = squared_norm(phi_rad);
    // dt_s > 0 and a theta_sq within the series imply every check of
    // step_checked: a NaN or Inf rate or dt_s (dt_s > 0) gives a NaN or Inf
    // phi, so a theta_sq that fails the compare.
    if (dt_s > T(0) && theta_sq <= kStepSeriesLimitSq) {
      step_series(phi_rad, theta_sq, frame);
      return Status::ok;
    }
    return step_checked(rate_rad_s, dt_s, frame);
  }

  SORA_DETAIL_NOINLINE constexpr Status step_checked(const Vec3<T>& rate_rad_s, T dt_s,
                                                     Frame frame) {
    if (!(dt_s > T(0)) || !is_finite(dt_s) || !is_finite(rate_rad_s)) {
      return Status::invalid_argument;
    }
    const Vec3<T> phi_rad = dt_s * rate_rad_s;
    if (!is_finite(phi_rad)) return Status::out_of_range;  // finite * finite overflowed
    return apply_rotation_vector(phi_rad, frame);
  }

  // phi = k * counts for one axis: hi * counts exact, one rounding.
  constexpr T raw_phi(std::int16_t c) const {
    const T counts = static_cast<T>(c);
    return raw_scale_.hi * counts + raw_scale_.lo * counts;
  }

  constexpr Status step_raw(const Vec3<std::int16_t>& raw, Frame frame) {
    if (!raw_series_only_) return step_raw_checked(raw, frame);
    // set_raw_scale() proved that every int16 triple gives a finite phi
    // within the series: nothing to check per sample. The rail distances
    // ORed are 0x7FFF when one of them is (each is <= 0x7FFF): one compare
    // rules out clipping in the common case.
    const std::uint32_t rails = rail_distance(raw.x) | rail_distance(raw.y) | rail_distance(raw.z);
    const Vec3<T> phi_rad{raw_phi(raw.x), raw_phi(raw.y), raw_phi(raw.z)};
    step_series(phi_rad, squared_norm(phi_rad), frame);
    if (rails == 0x7FFFu && any_clipped(raw)) return count_clipped();
    return Status::ok;
  }

  SORA_DETAIL_NOINLINE constexpr Status step_raw_checked(const Vec3<std::int16_t>& raw,
                                                         Frame frame) {
    if (!(raw_scale_.hi > T(0))) return Status::failed_precondition;
    const Vec3<T> phi_rad{raw_phi(raw.x), raw_phi(raw.y), raw_phi(raw.z)};
    // Finite scale times finite counts: a non-finite phi overflowed, as in
    // step_checked (not a NaN/Inf input, which invalid_argument means).
    if (!is_finite(phi_rad)) return Status::out_of_range;
    SORA_TRY(apply_rotation_vector(phi_rad, frame));
    return any_clipped(raw) ? count_clipped() : Status::ok;
  }

  SORA_DETAIL_NOINLINE constexpr Status count_clipped() {
    ++clipped_samples_;
    return Status::data_loss;
  }

  // Ones' complement magnitude: c for c >= 0, -c - 1 = ~c for c < 0, so
  // the two rails (+32767, -32768) and only they map to 0x7FFF. (c XOR its
  // sign mask: one instruction on ARM.)
  static constexpr std::uint32_t rail_distance(std::int16_t c) {
    const auto u = static_cast<std::uint32_t>(static_cast<std::int32_t>(c));
    return u ^ (0u - (u >> 31));
  }
  static constexpr bool any_clipped(const Vec3<std::int16_t>& raw) {
    return is_clipped_sample(raw.x) || is_clipped_sample(raw.y) || is_clipped_sample(raw.z);
  }

  // True when |k * counts|^2 as rounded stays within kStepSeriesLimitSq
  // for every int16 count triple (the worst is three counts of -32768):
  // 3 (2^15 (|hi| + |lo|))^2 with a relative margin of 2^-20 for the
  // roundings of phi and of its squared norm (a few ulps of T). Evaluated in
  // T, not double, so that a float image needs no soft double: its own four
  // roundings (hi + |lo|, m * m, 3 *, the margin; each <= 2^-24 for float)
  // fit with the step's few ulps under the 2^-20 margin.
  static constexpr bool raw_scale_in_series_range(const RawScale& k) {
    const T m = T(32768) * (k.hi + abs(k.lo));
    return T(3) * m * m * (T(1) + detail::pow2<T>(-20)) <= kStepSeriesLimitSq;
  }

  // hi * counts must be exact for |counts| <= 2^15.
  static constexpr int kScaleHiBits = std::numeric_limits<T>::digits - 15;

  // x rounded to `bits` significant bits (<= U's digits) for x >= 2^digits
  // times U's smallest normal (2^-969 double, 2^-102 float), in U's own
  // arithmetic (a float scale set on an FPU-less or single-precision core
  // costs no soft double); x <= 0, NaN and Inf are returned as is, and
  // smaller x gives 0 (a scale every set_raw_scale() refuses): there the
  // loop below would need a factor past U's range (an Inf, whose conversion
  // to uint64 was undefined behaviour).
  template <typename U>
  static constexpr U detail_round_to_bits(U x, int bits) {
    if (!(x > U(0)) || !is_finite(x)) return x;
    if (x < std::numeric_limits<U>::min() * detail::pow2<U>(std::numeric_limits<U>::digits)) {
      return U(0);
    }
    U scale = U(1);
    const U lo = static_cast<U>(std::uint64_t{1} << (bits - 1));
    while (x * scale >= U(2) * lo) scale *= U(0.5);
    while (x * scale < lo) scale *= U(2);
    // x * scale is in [2^(bits-1), 2^bits): + 0.5 is exact, and the
    // truncation rounds half up.
    const U m = static_cast<U>(static_cast<std::uint64_t>(x * scale + U(0.5)));
    return m / scale;  // scale is a power of two: exact
  }

  Quat<T> q_ = Quat<T>::identity();
  RawScale raw_scale_{T(0), T(0)};
  std::uint32_t clipped_samples_ = 0;
  bool raw_series_only_ = false;  ///< see raw_scale_in_series_range
};

}  // namespace sora
