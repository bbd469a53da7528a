// sora — the SORA integrator in fixed point (Q2.30 quaternion), for cores
// without an FPU.
//
// Same conventions and API shape as SoraIntegrator<T> (sora/integrator.hpp):
// swap the type and keep the calls. State: the attitude as four Q2.30 words
// (w = 1.0 is representable) with an 8-bit residual each, the raw-path scale
// and a clipped-sample count, 32 bytes in all; no static or global state, so integrators for several
// IMUs can run side by side.
//
// One sample's rotation vector phi enters as exact products p_i * 2^-shift
// (counts * k, or rate * dt), and is normalised to 31-bit mantissas with a
// common exponent, so phi keeps 31 significant bits whatever the rate (a
// plain fixed format would lose relative precision on slow rates, and the
// rounding of a constant rate is the same every sample: it adds up).
//
// Per sample, for theta = |phi| <= 1/4 rad (2000 deg/s down to 140 Hz),
// no sqrt, no division, no table:
//   t = theta^2                                                   (Q1.31)
//   u = 1 - 2 sin(theta/2)/theta = t/24 - t^2/1920 + t^3/322560   (2^-38 units)
//   a = 1 - cos(theta/2)         = t/8 - t^2/384 + t^3/46080      (2^-37 units)
//   v = sin(theta/2)/theta phi   = (phi - u phi)/2
//   q <- q - a q + q (x) (0, v)        (body; (0, v) (x) q for reference)
// The series are cut where the first omitted term, theta^8/10321920 and
// theta^8/92897280 at theta = 1/4, is below 2^-39, far under the 2^-30 LSB.
// As in the float integrator the step is an increment: q times cos(theta/2),
// a number a few LSB below 1, would round the same way sample after sample.
// Above 1/4 rad (low output rates, fast spins, up to max_step_angle_rad) the
// general path takes theta = isqrt(theta^2), sin and cos of theta/2 from the
// quarter-wave table (sora/fixed/trig.hpp) and divides by theta once per axis.
//
// Error feedback: each new component is formed at 2^-38 and split into the
// Q2.30 word and an 8-bit residual that the next step starts from. Without
// it, the rounding to 2^-30 repeats itself whenever the motion does (a
// constant spin revisits the same attitudes every two turns) and adds up
// coherently: 1.1e-5 rad after 1000 turns, against 2e-6 with it.
//
// Renormalisation each step: q <- q - q (|q|^2 - 1)/2, one Newton step on
// 1/|q| from 1, at the same 2^-38 resolution, so |q|^2 stays within a few
// LSB of 1 indefinitely.
//
// Rounding: every product is rounded to nearest (sora/fixed/q.hpp's
// round_shift, ties away from zero); nothing truncates. No operation can
// overflow: the bound of every intermediate is stated where it is formed.
#pragma once

#include <cstdint>

#include "sora/conventions.hpp"
#include "sora/fixed/fixed_math.hpp"
#include "sora/fixed/fixed_scale.hpp"
#include "sora/fixed/q.hpp"
#include "sora/fixed/trig.hpp"
#include "sora/integrator.hpp"
#include "sora/quat.hpp"
#include "sora/status.hpp"
#include "sora/vec3.hpp"

namespace sora {

namespace detail {

// v / 2^s rounded to nearest for any s >= 0; 0 once s >= 63 (|v| < 2^62 at
// every call site, so the exact result rounds to 0 there too).
constexpr std::int64_t round_shift_any(std::int64_t v, int s) {
  if (s >= 63) return 0;
  return round_shift<std::int64_t>(v, s);
}

constexpr std::uint64_t round_shift_unsigned(std::uint64_t v, int s) {
  if (s >= 64) return 0;
  if (s == 0) return v;
  return (v >> s) + ((v >> (s - 1)) & 1u);
}

// num / d rounded to nearest (ties away from zero), for d > 0 and |num| < 2^63.
constexpr std::int64_t round_div(std::int64_t num, std::int64_t d) {
  const auto mag = static_cast<std::int64_t>((abs_u64(num) + static_cast<std::uint64_t>(d / 2)) /
                                             static_cast<std::uint64_t>(d));
  return num < 0 ? -mag : mag;
}

// Number of significant bits of v > 0 (1..64), by binary search: Cortex-M0
// has no CLZ instruction and this stays constexpr without builtins.
constexpr int bit_length(std::uint64_t v) {
  int n = 0;
  for (int step = 32; step > 0; step >>= 1) {
    if ((v >> step) != 0) {
      v >>= step;
      n += step;
    }
  }
  return n + 1;
}

// Q1.31 raw product, rounded: |a|, |b| <= 2^31 gives |a b| <= 2^62.
constexpr std::int32_t mul_q31(std::int32_t a, std::int32_t b) {
  return saturate<std::int32_t>(round_shift<std::int64_t>(std::int64_t{a} * b, 31));
}

constexpr std::int32_t q31_const(double x) { return Q1_31(x).raw(); }

// Hamilton product of q (raw Q2.30 words, |q| ~ 1) with d = (d0, dv), every
// product kept exact in int64:
//   body:      q (x) d = (d0 w - qv.dv,  d0 qv + w dv + qv x dv)
//   reference: d (x) q = (d0 w - qv.dv,  d0 qv + w dv - qv x dv)
// Callers bound |d0| <= 2^31 and |dv_i| <= 2^31 with |q| |d| <= 2^62.
struct Wide4 {
  std::int64_t w, x, y, z;
};
constexpr Wide4 hamilton_wide(const Quat<Q2_30>& q, std::int64_t d0, const std::int64_t (&dv)[3],
                              Frame frame) {
  const std::int64_t w = q.w.raw(), x = q.x.raw(), y = q.y.raw(), z = q.z.raw();
  const std::int64_t cx = y * dv[2] - z * dv[1];
  const std::int64_t cy = z * dv[0] - x * dv[2];
  const std::int64_t cz = x * dv[1] - y * dv[0];
  const std::int64_t sign = frame == Frame::body ? 1 : -1;
  return {d0 * w - (x * dv[0] + y * dv[1] + z * dv[2]), d0 * x + w * dv[0] + sign * cx,
          d0 * y + w * dv[1] + sign * cy, d0 * z + w * dv[2] + sign * cz};
}

}  // namespace detail

class SoraIntegratorFixed {
 public:
  using Scalar = Q2_30;

  /// Largest per-sample angle accepted (rad), as in the float integrator.
  static constexpr double max_step_angle_rad = 1024.0 * 3.14159265358979323846;
  /// Per-sample angle (rad) up to which the series path is used.
  static constexpr double series_limit_rad = 0.25;

  /// Starts at the identity attitude, with no raw scale.
  constexpr SoraIntegratorFixed() = default;

  /// Starts at q0 normalised (see reset).
  explicit constexpr SoraIntegratorFixed(const Quat<Q2_30>& q0) { reset(q0); }

  /// Sets the attitude to q0 / |q0| (rounded to Q2.30); the zero quaternion
  /// gives the identity. Uses one isqrt and four divisions: configuration
  /// time, not the per-sample path.
  constexpr void reset(const Quat<Q2_30>& q0 = Quat<Q2_30>::identity()) {
    q_ = q0;
    normalise_exactly();
  }

  /// The attitude q0 of a floating-point quaternion, normalised in T and
  /// rounded to Q2.30 (for start-up from a float or double estimate).
  template <typename T>
  static constexpr Quat<Q2_30> to_fixed(const Quat<T>& q0) {
    const Quat<T> n = normalized(q0);
    return {Q2_30(n.w), Q2_30(n.x), Q2_30(n.y), Q2_30(n.z)};
  }

  /// Sets the attitude from a float or double quaternion (see to_fixed).
  template <typename T>
  constexpr void reset_to(const Quat<T>& q0) {
    reset(to_fixed(q0));
  }

  /// The raw-path scale type, and the scale for k rad per LSB (config time).
  using RawScale = FixedScale;
  static constexpr RawScale make_raw_scale(double rad_per_lsb) {
    return FixedScale::from_double(rad_per_lsb);
  }

  /// Current attitude, body -> reference, |q|^2 within a few LSB of 1.
  constexpr const Quat<Q2_30>& orientation() const { return q_; }

  /// The attitude converted to float or double (exact for double).
  /// The attitude converted to float or double, with the sub-LSB residual
  /// the integrator carries (see the file comment); exact for double.
  template <typename T>
  constexpr Quat<T> orientation_as() const {
    constexpr double lsb38 = 1.0 / 274877906944.0;  // 2^-38
    auto c = [](Q2_30 word, std::int8_t rest) {
      return static_cast<T>(static_cast<double>(word) + rest * lsb38);
    };
    return {c(q_.w, residual_[0]), c(q_.x, residual_[1]), c(q_.y, residual_[2]),
            c(q_.z, residual_[3])};
  }

  /// Sets the fast path's scale k = (rad/s per LSB) * dt in rad per LSB
  /// (build it with FixedScale::from_double(k), ideally constexpr). Returns
  /// ok, or invalid_argument for an invalid scale (the old one is kept).
  [[nodiscard]] constexpr Status set_raw_scale(FixedScale rad_per_lsb) {
    if (!rad_per_lsb.valid()) return Status::invalid_argument;
    k_ = rad_per_lsb;
    return Status::ok;
  }
  constexpr FixedScale raw_scale() const { return k_; }

  /// Fast path: one raw 16-bit body-frame gyro sample, phi = k * raw exactly
  /// (47-bit products) before normalisation. Returns ok; failed_precondition
  /// when no scale was set (state unchanged); data_loss when a component sits
  /// at a rail (+32767 or -32768, the sensor clipped): that sample is still
  /// integrated, as the best value there is, and counted in clipped_samples().
  [[nodiscard]] constexpr Status update_raw(const Vec3<std::int16_t>& raw) {
    return step_raw(raw, Frame::body);
  }
  /// As update_raw, for a sample expressed in the reference frame.
  [[nodiscard]] constexpr Status update_raw_reference(const Vec3<std::int16_t>& raw) {
    return step_raw(raw, Frame::reference);
  }

  /// One body-frame rate (rad/s, any Q format with int32 storage) held for
  /// dt_s. Returns ok; invalid_argument for an invalid dt_s (dt <= 0 cannot be
  /// represented); out_of_range past max_step_angle_rad. State unchanged on
  /// any error.
  template <int F>
  [[nodiscard]] constexpr Status update(const Vec3<Q<std::int32_t, F>>& rate_rad_s,
                                        FixedScale dt_s) {
    return step_rate(rate_rad_s, dt_s, Frame::body);
  }
  template <int F>
  [[nodiscard]] constexpr Status update_reference(const Vec3<Q<std::int32_t, F>>& rate_rad_s,
                                                  FixedScale dt_s) {
    return step_rate(rate_rad_s, dt_s, Frame::reference);
  }

  /// One rotation vector (rad, any int32 Q format) in the given frame.
  /// Returns ok, or out_of_range past max_step_angle_rad (state unchanged).
  template <int F>
  [[nodiscard]] constexpr Status apply_rotation_vector(const Vec3<Q<std::int32_t, F>>& phi_rad,
                                                       Frame frame) {
    const std::int64_t p[3] = {phi_rad.x.raw(), phi_rad.y.raw(), phi_rad.z.raw()};
    return apply(p, F, frame);
  }

  /// One rotation vector given exactly as phi_i = p_i * 2^-p_shift (rad),
  /// the form every step above reduces to (for callers that build phi in
  /// exact integers, e.g. the higher-order step, sora/fixed/
  /// coning_integrator_fixed.hpp). Returns ok; invalid_argument for some
  /// |p_i| >= 2^62 or p_shift outside [-64, 256]; out_of_range past
  /// max_step_angle_rad. State unchanged on any error.
  [[nodiscard]] constexpr Status apply_scaled_rotation_vector(const std::int64_t (&p)[3],
                                                              int p_shift, Frame frame) {
    constexpr std::int64_t limit = std::int64_t{1} << 62;
    for (const std::int64_t v : p) {
      if (v >= limit || v <= -limit) return Status::invalid_argument;
    }
    if (p_shift < -64 || p_shift > 256) return Status::invalid_argument;
    return apply(p, p_shift, frame);
  }

  /// Raw samples that were clipped at a rail (see update_raw). Wraps at 2^32.
  constexpr std::uint32_t clipped_samples() const { return clipped_samples_; }

 private:
  template <int F>
  constexpr Status step_rate(const Vec3<Q<std::int32_t, F>>& rate, FixedScale dt, Frame frame) {
    if (!dt.valid()) return Status::invalid_argument;
    // |rate raw| <= 2^31, mantissa < 2^31: products below 2^62.
    const std::int64_t m = dt.mantissa;
    const std::int64_t p[3] = {rate.x.raw() * m, rate.y.raw() * m, rate.z.raw() * m};
    return apply(p, F + dt.shift, frame);
  }

  constexpr Status step_raw(const Vec3<std::int16_t>& raw, Frame frame) {
    if (!k_.valid()) return Status::failed_precondition;
    const std::int64_t m = k_.mantissa;  // |raw| <= 2^15: products below 2^46
    const std::int64_t p[3] = {raw.x * m, raw.y * m, raw.z * m};
    const Status s = apply(p, k_.shift, frame);
    if (s != Status::ok) return s;
    if (is_clipped_sample(raw.x) || is_clipped_sample(raw.y) || is_clipped_sample(raw.z)) {
      ++clipped_samples_;
      return Status::data_loss;
    }
    return Status::ok;
  }

  // phi_i = p_i * 2^-p_shift exactly, |p_i| < 2^62.
  constexpr Status apply(const std::int64_t (&p)[3], int p_shift, Frame frame) {
    std::uint64_t largest = detail::abs_u64(p[0]);
    if (detail::abs_u64(p[1]) > largest) largest = detail::abs_u64(p[1]);
    if (detail::abs_u64(p[2]) > largest) largest = detail::abs_u64(p[2]);
    if (largest == 0) return Status::ok;  // no rotation: nothing to do
    // Mantissas m_i with 31 significant bits, |m_i| <= 2^31 (rounding may
    // reach 2^31 exactly, hence int64), and phi_i = m_i * 2^-e.
    const int bits = detail::bit_length(largest);
    std::int64_t m[3] = {};
    int e = p_shift;
    if (bits > 31) {
      const int down = bits - 31;
      for (int i = 0; i < 3; ++i) m[i] = detail::round_shift<std::int64_t>(p[i], down);
      e -= down;
    } else {
      const std::int64_t up = std::int64_t{1} << (31 - bits);
      for (int i = 0; i < 3; ++i) m[i] = p[i] * up;  // exact
      e += 31 - bits;
    }
    // max |m_i| >= 2^30, so theta >= 2^(30 - e): e < 18 means theta > 4096 rad.
    if (e < 18) return Status::out_of_range;
    // S = |m|^2 <= 3 * 2^62 < 2^64; theta^2 = S * 2^-2e.
    std::uint64_t s_sum = 0;
    for (int i = 0; i < 3; ++i) s_sum += static_cast<std::uint64_t>(m[i] * m[i]);
    // Series path iff theta^2 <= 1/16, i.e. S <= 2^(2e - 4) (2e - 4 >= 32 here).
    const int limit_shift = 2 * e - 4;
    const bool series = limit_shift >= 62 || s_sum <= (std::uint64_t{1} << limit_shift);
    detail::Wide4 next{};
    if (series) {
      next = series_step(m, e, s_sum, frame);
    } else {
      const Status st = general_step(m, e, s_sum, frame, next);
      if (st != Status::ok) return st;
    }
    store(next);
    renormalise();
    return Status::ok;
  }

  constexpr detail::Wide4 series_step(const std::int64_t (&m)[3], int e, std::uint64_t s_sum,
                                    Frame frame) const {
    using detail::mul_q31;
    using detail::q31_const;
    // t = theta^2 in Q1.31: S * 2^(31 - 2e), 2e - 31 >= 5; t <= 2^27.
    const auto t = static_cast<std::int32_t>(detail::round_shift_unsigned(s_sum, 2 * e - 31));
    // 1 - 2 sin(theta/2)/theta = t/24 - t^2/1920 + t^3/322560 =: u, so that
    // v = s phi = phi/2 - (u/2) phi: the phi/2 part is exact (an exponent
    // change) and only the small correction u phi is rounded. s itself in
    // Q1.31 would round to 2^-31 absolute, 2^-30 relative, the same every
    // sample of a constant rate: 3e-6 rad over 1000 turns.
    constexpr std::int32_t u0 = q31_const(1.0 / 24.0);
    constexpr std::int32_t u1 = q31_const(-1.0 / 1920.0);
    constexpr std::int32_t u2 = q31_const(1.0 / 322560.0);
    const std::int32_t u_poly = u0 + mul_q31(t, u1 + mul_q31(t, u2));  // ~1/24, Q1.31
    // u in 2^-38 units: t u_poly < 2^27 * 2^27 * 2^-24 = 2^30.
    const std::int64_t u = detail::round_shift<std::int64_t>(std::int64_t{t} * u_poly, 24);
    constexpr std::int32_t a0 = std::int32_t{1} << 28;  // 1/8
    constexpr std::int32_t a1 = q31_const(-1.0 / 384.0);
    constexpr std::int32_t a2 = q31_const(1.0 / 46080.0);
    const std::int32_t a_poly = a0 + mul_q31(t, a1 + mul_q31(t, a2));  // ~1/8, Q1.31
    // a = t * a_poly in 2^-37 units: t a_poly < 2^27 * 2^28 * 2^-25 = 2^30.
    const std::int64_t a = detail::round_shift<std::int64_t>(std::int64_t{t} * a_poly, 25);
    // v_i = phi_i (1 - u)/2 = (m_i - m_i u) 2^-(e + 1): 31 significant bits,
    // |v| <= |m| < 2^31.8 in these units.
    const std::int64_t v[3] = {m[0] - detail::round_shift<std::int64_t>(m[0] * u, 38),
                               m[1] - detail::round_shift<std::int64_t>(m[1] * u, 38),
                               m[2] - detail::round_shift<std::int64_t>(m[2] * u, 38)};
    // |q| |v| < 2^30.01 * 2^31.8: every sum below 2^62.
    const detail::Wide4 b = detail::hamilton_wide(q_, 0, v, frame);
    // New state at 2^-38 (kResidualBits below the Q2.30 LSB): the kept
    // residual plus the increment, each product rounded once.
    const int b_shift = e + 1 - kResidualBits;  // >= 11
    const detail::Wide4 x = wide_state();
    auto next = [&](Q2_30 qj, std::int64_t xj, std::int64_t bj) {
      return xj - detail::round_shift<std::int64_t>(qj.raw() * a, 37 - kResidualBits) +
             detail::round_shift_any(bj, b_shift);
    };
    return {next(q_.w, x.w, b.w), next(q_.x, x.x, b.x), next(q_.y, x.y, b.y),
            next(q_.z, x.z, b.z)};
  }

  constexpr Status general_step(const std::int64_t (&m)[3], int e, std::uint64_t s_sum,
                                Frame frame, detail::Wide4& out) const {
    // theta = theta_m 2^-e, theta_m in [2^30, 2^31.8).
    const std::uint64_t theta_m = isqrt64_rounded(s_sum);
    // theta <= max_step  <=>  theta_m 2^(40 - e) <= max_step 2^40 (e >= 18).
    constexpr auto max_theta_2p40 = static_cast<std::uint64_t>(1024.0 * 3.14159265358979323846 *
                                                               1099511627776.0);
    if (e < 40 && (theta_m << (40 - e)) > max_theta_2p40) return Status::out_of_range;
    // Binary angle of theta/2 (full turn 2^32): theta/(4 pi) 2^32 =
    // theta_m (2^32/pi) 2^-(e + 2); the product is below 2^31.8 * 2^30.4.
    constexpr std::uint64_t inv_pi_q32 = 1367130551u;  // round(2^32 / pi)
    const auto half_angle_bam = static_cast<std::uint32_t>(
        detail::round_shift_unsigned(theta_m * inv_pi_q32, e + 2) & 0xFFFFFFFFu);
    const SinCosQ31 sc = sincos_bam32(half_angle_bam);
    // v_i = sin(theta/2) m_i / theta_m in Q1.31 (|m_i| <= theta_m + 1/2).
    std::int64_t v[3] = {};
    const auto d = static_cast<std::int64_t>(theta_m);
    for (int i = 0; i < 3; ++i) {
      const std::int64_t num = std::int64_t{sc.sin.raw()} * m[i];  // |num| <= 2^62
      v[i] = detail::saturate<std::int32_t>(detail::round_div(num, d));
    }
    // q (x) (cos, v) at 2^-61: |q| |(cos, v)| <= 2^61.01.
    const detail::Wide4 r = detail::hamilton_wide(q_, sc.cos.raw(), v, frame);
    // To 2^-38; the residual is carried over unrotated (its rotation would
    // change it by less than its own 2^-38 quantum times |v| <= 1).
    const detail::Wide4 x = wide_state();
    auto to_wide = [](std::int64_t rj, std::int64_t xj, Q2_30 qj) {
      return detail::round_shift<std::int64_t>(rj, 31 - kResidualBits) + (xj - qj.raw() * kResidualOne);
    };
    out = {to_wide(r.w, x.w, q_.w), to_wide(r.x, x.x, q_.x), to_wide(r.y, x.y, q_.y),
           to_wide(r.z, x.z, q_.z)};
    return Status::ok;
  }

  // The state at 2^-38: q * 2^8 + residual, |x| < 2^39.
  constexpr detail::Wide4 wide_state() const {
    return {std::int64_t{q_.w.raw()} * kResidualOne + residual_[0],
            std::int64_t{q_.x.raw()} * kResidualOne + residual_[1],
            std::int64_t{q_.y.raw()} * kResidualOne + residual_[2],
            std::int64_t{q_.z.raw()} * kResidualOne + residual_[3]};
  }

  // Splits a 2^-38 value into the nearest Q2.30 word (ties up) and the
  // residual in [-128, 127]: the rounding error is kept, not lost, so it
  // cannot add up from sample to sample (error feedback).
  constexpr void store(const detail::Wide4& x) {
    const std::int64_t v[4] = {x.w, x.x, x.y, x.z};
    std::int32_t words[4] = {};
    for (int i = 0; i < 4; ++i) {
      const std::int64_t word = detail::floor_shift<std::int64_t>(v[i] + kResidualOne / 2, kResidualBits);
      words[i] = detail::saturate<std::int32_t>(word);
      const std::int64_t rest = v[i] - std::int64_t{words[i]} * kResidualOne;
      residual_[i] = static_cast<std::int8_t>(rest < -128 ? -128 : (rest > 127 ? 127 : rest));
    }
    q_ = {Q2_30::from_raw(words[0]), Q2_30::from_raw(words[1]), Q2_30::from_raw(words[2]),
          Q2_30::from_raw(words[3])};
  }

  // |q|^2 - 1 at 2^-68, residual included to first order:
  // |q + r|^2 = |q|^2 + 2 q.r + |r|^2, with |r|^2 < 2^-74 dropped.
  constexpr std::int64_t norm_error_2p68() const {
    const std::int64_t w = q_.w.raw(), x = q_.x.raw(), y = q_.y.raw(), z = q_.z.raw();
    const std::int64_t sq = w * w + x * x + y * y + z * z - (std::int64_t{1} << 60);  // 2^-60
    const std::int64_t qr = w * residual_[0] + x * residual_[1] + y * residual_[2] + z * residual_[3];
    // sq at 2^-68 needs a factor 2^8; clamp first so that cannot overflow.
    constexpr std::int64_t limit = std::int64_t{1} << 50;
    const std::int64_t sq_c = sq > limit ? limit : (sq < -limit ? -limit : sq);
    return sq_c * kResidualOne + 2 * qr;  // 2 q.r is at 2^-68 already
  }

  constexpr void renormalise() {
    // eps = |q|^2 - 1 in 2^-40 units; q <- q - q eps/2, at 2^-38.
    const std::int64_t eps = detail::round_shift<std::int64_t>(norm_error_2p68(), 28);
    if (eps > (std::int64_t{1} << 28) || eps < -(std::int64_t{1} << 28)) {
      normalise_exactly();  // |q|^2 off by > 2^-12: never after a valid step
      return;
    }
    // q_j eps / 2 at 2^-(30 + 40 + 1) -> 2^-38: shift 33; |q_j eps| < 2^59.
    const detail::Wide4 x = wide_state();
    store({x.w - detail::round_shift<std::int64_t>(q_.w.raw() * eps, 33),
           x.x - detail::round_shift<std::int64_t>(q_.x.raw() * eps, 33),
           x.y - detail::round_shift<std::int64_t>(q_.y.raw() * eps, 33),
           x.z - detail::round_shift<std::int64_t>(q_.z.raw() * eps, 33)});
  }

  // q / |q| with |q| from an exact integer square root; zero gives identity.
  // Clears the residual.
  constexpr void normalise_exactly() {
    for (std::int8_t& r : residual_) r = 0;
    // Only the direction matters: halve an input whose |q|^2 could reach
    // 4 * 2^62 (any component at 2^30 or beyond), so the sum fits int64.
    std::int64_t c[4] = {q_.w.raw(), q_.x.raw(), q_.y.raw(), q_.z.raw()};
    bool large = false;
    for (std::int64_t v : c) large = large || v >= (std::int64_t{1} << 30) || v <= -(std::int64_t{1} << 30);
    if (large) {
      for (std::int64_t& v : c) v = detail::floor_shift<std::int64_t>(v, 1);
      q_ = {Q2_30::from_raw(static_cast<std::int32_t>(c[0])), Q2_30::from_raw(static_cast<std::int32_t>(c[1])),
            Q2_30::from_raw(static_cast<std::int32_t>(c[2])), Q2_30::from_raw(static_cast<std::int32_t>(c[3]))};
    }
    const std::int64_t n2 = c[0] * c[0] + c[1] * c[1] + c[2] * c[2] + c[3] * c[3];  // < 2^62
    if (n2 == 0) {
      q_ = Quat<Q2_30>::identity();
      return;
    }
    // |q| = r 2^-30 with r = sqrt(n2) rounded, in [1, 2^31].
    const auto r = static_cast<std::int64_t>(isqrt64_rounded(static_cast<std::uint64_t>(n2)));
    auto scale = [r](Q2_30 word) {
      const std::int64_t num = std::int64_t{word.raw()} * (std::int64_t{1} << 30);  // |num| <= 2^60
      return Q2_30::from_raw(detail::saturate<std::int32_t>(detail::round_div(num, r)));
    };
    q_ = {scale(q_.w), scale(q_.x), scale(q_.y), scale(q_.z)};
  }

  // Bits of state kept below the Q2.30 LSB.
  static constexpr int kResidualBits = 8;
  static constexpr std::int64_t kResidualOne = std::int64_t{1} << kResidualBits;

  Quat<Q2_30> q_ = Quat<Q2_30>::identity();
  std::int8_t residual_[4] = {};  ///< sub-LSB part of q_, in 2^-38 units
  FixedScale k_{};
  std::uint32_t clipped_samples_ = 0;
};

}  // namespace sora
