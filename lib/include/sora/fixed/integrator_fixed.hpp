// SPDX-License-Identifier: MIT
// sora — the SORA integrator in fixed point (Q2.30 quaternion), for cores
// without an FPU.
//
// Same conventions and API shape as SoraIntegrator<T> (sora/integrator.hpp):
// swap the type and keep the calls. State: the attitude as four Q2.30 words
// (w = 1.0 is representable) with an 8-bit residual each, the raw-path scale
// and a clipped-sample count, 32 bytes in all; no static or global state,
// so integrators for several IMUs can run side by side.
//
// Per sample: phi (exact products counts * k or rate * dt) is normalised to
// 31-bit mantissas with a common exponent; for theta = |phi| <= 1/4 rad
// (2000 deg/s down to 140 Hz) the step q <- q + q (x) (-a, v) takes
// a = 1 - cos(theta/2) and v = sin(theta/2)/theta phi from three-term series
// in theta^2 (no sqrt, division or table); larger steps take isqrt and the
// quarter-wave sin/cos table, out of line. Every product is an exact
// 32 x 32 -> 64 (detail::mul_wide); each component is formed at 2^-38 and
// kept as the Q2.30 word plus an 8-bit residual (error feedback); a Newton
// renormalisation runs every 16 steps and after every table step. Inside the
// step ties round up (shift_right_half_up_*, sora/fixed/rounding.hpp); nothing
// truncates, and the bound of every intermediate is stated where it is formed.
//
// The derivation (series and their cut, the product count per sample and
// which products need 64 bits, the error-feedback and renormalisation
// bounds, the rounding policy) is in docs/fixed_point.md, "The step in
// detail".
#pragma once

#include "sora/detail/require_cxx17.hpp"  // first: a clear error below C++17

#include <cstdint>

#include "sora/conventions.hpp"
#include "sora/detail/compiler.hpp"
#include "sora/fixed/fixed_math.hpp"
#include "sora/fixed/fixed_scale.hpp"
#include "sora/fixed/int_bits.hpp"
#include "sora/fixed/mul_wide.hpp"
#include "sora/fixed/q.hpp"
#include "sora/fixed/rounding.hpp"
#include "sora/fixed/trig.hpp"
#include "sora/integrator.hpp"
#include "sora/integrator_contract.hpp"
#include "sora/quat.hpp"
#include "sora/status.hpp"
#include "sora/vec3.hpp"

namespace sora {

class SoraIntegratorFixed {
 public:
  // The members below are the integrator contract (sora/integrator_contract.hpp,
  // which states units and every status once); comments here add what is
  // particular to this integrator.
  using Scalar = Q2_30;
  using Dt = FixedScale;

  /// Largest per-sample angle accepted (rad), as in the float integrator.
  static constexpr double max_step_angle_rad = sora::max_step_angle_rad;
  /// |phi|^2 (rad^2) up to which the series path is used: theta <= 1/4 rad.
  static constexpr double series_limit_sq_rad2 = 0.0625;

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
  /// k given exactly: it is the RawScale already.
  static constexpr RawScale make_raw_scale(FixedScale k) { return k; }

  /// Current attitude, body -> reference, |q|^2 within a few LSB of 1.
  constexpr const Quat<Q2_30>& orientation() const { return q_; }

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
  [[nodiscard]] constexpr Status set_raw_scale(const FixedScale& rad_per_lsb) {
    if (!rad_per_lsb.valid()) return Status::invalid_argument;
    k_mantissa_ = rad_per_lsb.mantissa;
    k_shift_ = static_cast<std::int16_t>(rad_per_lsb.shift);  // [-31, 192]
    return Status::ok;
  }
  /// The scale in use (invalid, mantissa 0, until one is set).
  constexpr FixedScale raw_scale() const { return {k_mantissa_, k_shift_}; }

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
    const auto m = static_cast<std::int32_t>(dt.mantissa);
    const std::int64_t p[3] = {detail::mul_wide(rate.x.raw(), m), detail::mul_wide(rate.y.raw(), m),
                               detail::mul_wide(rate.z.raw(), m)};
    return apply(p, F + dt.shift, frame);
  }

  constexpr Status step_raw(const Vec3<std::int16_t>& raw, Frame frame) {
    if (k_mantissa_ == 0) return Status::failed_precondition;
    SORA_TRY(apply_raw(raw, frame));
    if (is_clipped_sample(raw.x) || is_clipped_sample(raw.y) || is_clipped_sample(raw.z)) {
      ++clipped_samples_;
      return Status::data_loss;
    }
    return Status::ok;
  }

  // apply() for phi_i = raw_i k_m 2^-k_shift. When optimising for size
  // (-Os: __OPTIMIZE_SIZE__) it is apply() itself on the exact 47-bit
  // products: a second normalisation costs ~270 bytes of flash on Cortex-M0
  // (against the fixed path's 4 KiB budget at -Os) and saves ~130
  // instructions per sample there at -O2. Both give the same mantissas, so the same step, bit for
  // bit (the rate path is apply() on the same products, and tests/fixed_integrator_ test.cpp
  // RatePathEqualsRawPathForTheSameRotation checks the two agree). Otherwise, the same mantissas
  // without the 64-bit search: the counts are first scaled so the largest has 16 bits, p'_i = raw_i
  // 2^up k_m with max |p'| in [2^45, 2^47), whose canonical mantissas are round(p' / 2^down), down
  // = 15 or 16 (+1 on a carry).
  constexpr Status apply_raw(const Vec3<std::int16_t>& raw, Frame frame) {
#if defined(__OPTIMIZE_SIZE__)
    const auto k = static_cast<std::int32_t>(k_mantissa_);
    const std::int64_t p[3] = {detail::mul_wide(raw.x, k), detail::mul_wide(raw.y, k),
                               detail::mul_wide(raw.z, k)};
    return apply(p, k_shift_, frame);
#else
    const std::int32_t rx = raw.x, ry = raw.y, rz = raw.z;
    std::uint32_t r = detail::abs_u32(rx);
    if (detail::abs_u32(ry) > r) r = detail::abs_u32(ry);
    if (detail::abs_u32(rz) > r) r = detail::abs_u32(rz);
    if (r == 0) return Status::ok;                // no rotation: nothing to do
    const int up = 16 - detail::bit_length32(r);  // r <= 2^15
    const std::uint64_t largest = detail::mul_wide_u(r << up, k_mantissa_);
    int down = (largest >> 46) != 0 ? 16 : 15;
    // The largest rounds up to 2^31 iff largest + 2^(down-1) >= 2^(31+down),
    // a test on the high word: then one bit fewer.
    const auto rounded_hi =
        static_cast<std::uint32_t>((largest + (std::uint32_t{1} << (down - 1))) >> 32);
    if ((rounded_hi >> (down - 1)) != 0) ++down;
    const auto km = static_cast<std::int32_t>(k_mantissa_);
    const std::int32_t scale = std::int32_t{1} << up;  // raw 2^up < 2^16
    const std::int32_t m[3] = {
        detail::shift_right_half_up_64to32(detail::mul_wide(rx * scale, km), down),
        detail::shift_right_half_up_64to32(detail::mul_wide(ry * scale, km), down),
        detail::shift_right_half_up_64to32(detail::mul_wide(rz * scale, km), down)};
    return apply_mantissas(m, k_shift_ + up - down, frame);
#endif
  }

  // phi_i = p_i * 2^-p_shift exactly, |p_i| < 2^62. Normalises phi to
  // mantissas m_i with a common exponent e, phi_i = m_i 2^-e, rounded to
  // nearest (ties up, see shift_right_half_up_64) with max |m_i| in [2^30, 2^31):
  // 31 significant bits at any rate.
  // The rule depends on phi alone, so every entry (raw, rate, rotation
  // vector) that gives the same phi takes the same step.
  constexpr Status apply(const std::int64_t (&p)[3], int p_shift, Frame frame) {
    const std::uint64_t largest = detail::max_abs3(p);
    if (largest == 0) return Status::ok;  // no rotation: nothing to do
    const int bits = detail::bit_length(largest);
    // Up (exact) or down (rounded) to max |m_i| in [2^30, 2^31). The
    // mantissas are initialised in place: a zero-filled array assigned
    // afterwards is a memset call on Cortex-M0.
    int down = 0;
    int up = 0;
    if (bits > 31) {
      down = bits - 31;
      // Rounding can carry the largest to 2^31: then one bit fewer.
      if (((largest >> (down - 1)) + 1) >> 1 == (std::uint64_t{1} << 31)) ++down;
      // |p_i| < 2^62, so bits <= 62 and down <= 32.
    } else {
      up = 31 - bits;
    }
    auto mantissa = [&](std::int64_t v) {
      return down > 0 ? detail::shift_right_half_up_64to32_le32(v, down)
                      : static_cast<std::int32_t>(v) * (std::int32_t{1} << up);  // exact, < 2^31
    };
    const std::int32_t m[3] = {mantissa(p[0]), mantissa(p[1]), mantissa(p[2])};
    return apply_mantissas(m, p_shift - down + up, frame);
  }

  // phi_i = m_i 2^-e with max |m_i| in [2^30, 2^31).
  constexpr Status apply_mantissas(const std::int32_t (&m)[3], int e, Frame frame) {
    // max |m_i| >= 2^30, so theta >= 2^(30 - e): e < 18 means theta > 4096 rad.
    if (e < 18) return Status::out_of_range;
    // S = |m|^2 < 3 * 2^62; theta^2 = S 2^-2e.
    const std::uint64_t s_sum = detail::mul_wide_u(detail::abs_u32(m[0]), detail::abs_u32(m[0])) +
                                detail::mul_wide_u(detail::abs_u32(m[1]), detail::abs_u32(m[1])) +
                                detail::mul_wide_u(detail::abs_u32(m[2]), detail::abs_u32(m[2]));
    // Series path iff theta^2 <= 1/16, i.e. S <= 2^(2e - 4): always for
    // e >= 34 (S < 2^64), never for e < 32 (S >= 2^60).
    const bool series = e >= 34 || (e >= 32 && s_sum <= (std::uint64_t{1} << (2 * e - 4)));
    if (series) {
      series_step(m, e, s_sum, frame);
    } else {
      SORA_TRY(general_step(m, e, s_sum, frame));
      renorm_countdown_ = 0;  // a large step: renormalise now
    }
    if (renorm_countdown_ == 0) {
      renormalise();
      renorm_countdown_ = kRenormInterval;
    }
    --renorm_countdown_;
    return Status::ok;
  }

  // The per-sample step, theta <= 1/4 (e >= 32): no sqrt, division or table.
  constexpr void series_step(const std::int32_t (&m)[3], int e, std::uint64_t s_sum, Frame frame) {
    // t = theta^2 at 2^-32: S 2^(32 - 2e), shift 2e - 32 >= 32; t <= 2^28.
    // From the high word: for k = 2e - 64 >= 1, round(S / 2^(32 + k)) =
    // floor((floor(hi / 2^(k-1)) + 1) / 2); for k = 0 the top bit of the
    // low word rounds.
    const auto hi = static_cast<std::uint32_t>(s_sum >> 32);
    const int k = 2 * e - 64;
    std::uint32_t t = 0;
    if (k == 0) {
      t = hi + (static_cast<std::uint32_t>(s_sum) >> 31);
    } else if (k <= 32) {
      t = ((hi >> (k - 1)) + 1) >> 1;
    }
    // The series in t with constant-shift 32-bit arithmetic. The t/1920 and
    // t/384 terms share t/480 (one rounded high-word product, error <= 1/2);
    // the t^2 terms need only ~10 bits, from th = floor(t / 2^14) <= 2^14
    // (th^2 <= 2^28, truncation error below 0.2 of the last unit).
    const std::uint32_t t480 = detail::mul_hi_round(t, 8947849u);  // round(2^32 / 480); <= 2^19.1
    const std::uint32_t th = t >> 14;
    const std::uint32_t th2 = (th * th) >> 8;  // <= 2^20
    // P = 1 - 2 sin(theta/2)/theta over t = 1/24 - t/1920 + t^2/322560 at
    // 2^-36 (1/24 = 2863311531, t^2/322560 = th2/1260, error < 6 units);
    // u = t P at 2^-36, <= 2^27.5: |u - exact| < 2^-37 + 6 2^-40, plus
    // t's own rounding (< 2^-33) over 24, < 2^-37.6.
    const std::uint32_t p_u = 2863311531u - 4 * t480 + ((th2 * 13) >> 14);
    const std::uint32_t u = detail::mul_hi_round(t, p_u);
    // Pa = (1 - cos(theta/2))/t = 1/8 - t/384 + t^2/46080 at 2^-34 (error
    // < 6 units); a = t Pa at 2^-38, <= 2^31 (a <= 1 - cos(1/8) < 2^-7).
    // a only scales q: its error, < 2^-39 + 6 2^-34 t <= 2^-35.4, is a norm
    // error that renormalisation removes.
    const std::uint32_t p_a = 0x80000000u - 5 * t480 + ((th2 * 91) >> 16);
    const auto a38 = static_cast<std::uint32_t>((detail::mul_wide_u(t, p_a) + 0x8000000u) >> 28);
    // d0 = -a in the units of v below, 2^-(e+1): a38 2^(e - 37), exact for
    // e >= 37 and then <= theta |m| / 4 < 2^28 (e >= 49 forces t = a38 = 0).
    std::int32_t d0 = 0;
    if (e >= 37) {
      if (e - 37 < 31) d0 = -static_cast<std::int32_t>(a38 << (e - 37));
    } else {
      d0 = -static_cast<std::int32_t>((a38 + (std::uint32_t{1} << (36 - e))) >> (37 - e));
    }
    // v = sin(theta/2)/theta phi = (phi - u phi)/2 = (m - u m) 2^-(e+1):
    // the phi/2 part is exact and only the small correction u m (< 2^22.5)
    // is rounded, so v keeps phi's 31 bits. (s = sin(theta/2)/theta itself
    // in Q1.31 would round to 2^-30 relative, the same every sample of a
    // constant rate: 3e-6 rad over 1000 turns.)
    auto ui = static_cast<std::int32_t>(u);
#ifdef SORA_OPAQUE_I32
    // GCC 12 knows ui >= 0 and then forms m ui as UMULL plus a sign
    // correction (3 instructions); hiding that makes each one SMULL.
    if (!detail::is_constant_evaluated()) ui = detail::opaque_i32(ui);
#endif
    using detail::mul_wide;
    using detail::shift_right_half_up_64;
    const auto v0 =
        static_cast<std::int32_t>(m[0] - shift_right_half_up_64(mul_wide(m[0], ui), 36));
    const auto v1 =
        static_cast<std::int32_t>(m[1] - shift_right_half_up_64(mul_wide(m[1], ui), 36));
    const auto v2 =
        static_cast<std::int32_t>(m[2] - shift_right_half_up_64(mul_wide(m[2], ui), 36));
    // q <- q + q (x) (-a, v), at 2^-(e+1): shift e + 1 - 8 to 2^-38.
    add_increment(d0, v0, v1, v2, e - 7, frame);
  }

  // q <- q + q (x) (d0, v) (body; (d0, v) (x) q for reference) with the
  // state at 2^-38: (d0, v) in units 2^-(shift + 8), so each exact product
  // with a Q2.30 word is at 2^-(38 + shift). Written as sums of products
  // (multiply-accumulates), the cross product q_v x v taking its sign from
  // the frame through c = +-v. Callers bound |q| |(d0, v)| < 2^62 and
  // |v_i| < 2^31 (so -v_i exists); each sum is rounded once, to 2^-38, and
  // added to the state with its residual. Shared by the series step, the
  // table step and renormalisation.
  constexpr void add_increment(std::int32_t d0, std::int32_t v0, std::int32_t v1, std::int32_t v2,
                               int shift, Frame frame) {
    using detail::mul_wide;
    const std::int32_t w = q_.w.raw(), x = q_.x.raw(), y = q_.y.raw(), z = q_.z.raw();
    const bool body = frame == Frame::body;
    const std::int32_t c0 = body ? v0 : -v0, c1 = body ? v1 : -v1, c2 = body ? v2 : -v2;
    // One component at a time (the old words are held in w..z): one 64-bit
    // sum live at once keeps the frame small.
    add_to_state(q_.w, residual_[0],
                 mul_wide(w, d0) + mul_wide(x, -v0) + mul_wide(y, -v1) + mul_wide(z, -v2), shift);
    add_to_state(q_.x, residual_[1],
                 mul_wide(x, d0) + mul_wide(w, v0) + mul_wide(y, c2) + mul_wide(z, -c1), shift);
    add_to_state(q_.y, residual_[2],
                 mul_wide(y, d0) + mul_wide(w, v1) + mul_wide(z, c0) + mul_wide(x, -c2), shift);
    add_to_state(q_.z, residual_[3],
                 mul_wide(z, d0) + mul_wide(w, v2) + mul_wide(x, c1) + mul_wide(y, -c0), shift);
  }

  // Large steps, theta > 1/4: isqrt, the sine table and one division per
  // axis. Kept out of line so the per-sample path stays small.
  SORA_DETAIL_NOINLINE constexpr Status general_step(const std::int32_t (&m)[3], int e,
                                                     std::uint64_t s_sum, Frame frame) {
    // theta = theta_m 2^-e, theta_m in [2^30, 2^31.8).
    const std::uint64_t theta_m = isqrt64_rounded(s_sum);
    // theta <= max_step  <=>  theta_m 2^(40 - e) <= max_step 2^40 (e >= 18).
    constexpr auto max_theta_2p40 =
        static_cast<std::uint64_t>(max_step_angle_rad * 1099511627776.0);
    if (e < 40 && (theta_m << (40 - e)) > max_theta_2p40) return Status::out_of_range;
    // Binary angle of theta/2 (full turn 2^32): theta/(4 pi) 2^32 =
    // theta_m (2^32/pi) 2^-(e + 2); the product is below 2^31.8 * 2^30.4.
    constexpr std::uint32_t inv_pi_q32 = 1367130551u;  // round(2^32 / pi)
    const auto half_angle_bam = static_cast<std::uint32_t>(
        detail::shift_right_half_away_u64(
            detail::mul_wide_u(static_cast<std::uint32_t>(theta_m), inv_pi_q32), e + 2) &
        0xFFFFFFFFu);
    const SinCosQ31 sc = sincos_bam32(half_angle_bam);
    // The increment q (x) (cos - 1, v) in Q2.30 (|(cos - 1, v)| <= 2,
    // cos - 1 >= -2 = INT32_MIN): v_i = sin(theta/2) m_i / theta_m, rounded
    // once (|m_i| < theta_m). The residual is carried over unrotated (its
    // rotation would change it by less than its own 2^-38 quantum).
    // round(s m_i / (2 theta_m)) = floor(floor((|s m_i| + theta_m) / theta_m) / 2)
    // (ties away from zero, as a division by 2 theta_m rounds them), with
    // theta_m < 2^32 and the quotient <= 2^32.
    const std::int32_t s = sc.sin.raw();
    const auto tm = static_cast<std::uint32_t>(theta_m);
    auto v = [s, tm](std::int32_t mi) {
      const std::int64_t num = detail::mul_wide(s, mi);
      const std::uint32_t q2 = detail::div_floor_u64_u32(detail::abs_u64(num) + tm, tm) >> 1;
      return num < 0 ? -static_cast<std::int32_t>(q2) : static_cast<std::int32_t>(q2);
    };
    const std::int32_t d0 = static_cast<std::int32_t>(detail::shift_right_half_away<std::int64_t>(
        std::int64_t{sc.cos.raw()} - (std::int64_t{1} << 31), 1));
    add_increment(d0, v(m[0]), v(m[1]), v(m[2]), 22, frame);
    return Status::ok;
  }

  // Adds b / 2^shift, rounded to nearest (ties up), to a component held at
  // 2^-38 (word 2^8 + residual) and splits the sum back into the nearest
  // Q2.30 word (ties up) and the residual in [-128, 127]: the rounding
  // error is kept, not lost, so it cannot add up from sample to sample
  // (error feedback). With t = floor(b / 2^(shift-1)), round(b / 2^shift)
  // = floor((t + 1) / 2), so U = t + 2 residual + 257 holds both results:
  // the word changes by floor(U / 2^9) (|.| < 2^30) and the residual is
  // bits 1..8 of U minus 128. |b| < 2^62, shift >= 1. The word saturates
  // rather than wrap (it never comes near 2 while |q| ~ 1).
  static constexpr void add_to_state(Q2_30& word, std::int8_t& residual, std::int64_t b,
                                     int shift) {
    std::int32_t dw = 0;
    std::uint32_t u_low = 0;  // the low word of U
    if (shift >= 33) {
      // t = floor(hi / 2^(shift - 33)) from the high word alone (|hi| < 2^30),
      // so U fits 32 bits: the usual case (theta below ~2^-7 rad).
      // A shift past 31 gives floor(hi / 2^31) = -1 or 0 for |hi| < 2^30, as
      // any larger one would: clamping it keeps one shift and no branch.
      const auto hi = static_cast<std::int32_t>(detail::shift_right_floor<std::int64_t>(b, 32));
      const std::int32_t t =
          detail::shift_right_floor<std::int32_t>(hi, shift - 33 < 31 ? shift - 33 : 31);
      const std::int32_t u = t + 2 * residual + 257;
      dw = detail::shift_right_floor<std::int32_t>(u, 9);
      u_low = static_cast<std::uint32_t>(u);
    } else {
      const std::int64_t u =
          detail::shift_right_floor<std::int64_t>(b, shift - 1) + 2 * residual + 257;
      dw = static_cast<std::int32_t>(detail::shift_right_floor<std::int64_t>(u, 9));
      u_low = static_cast<std::uint32_t>(u);
    }
    residual = static_cast<std::int8_t>(static_cast<std::int32_t>((u_low >> 1) & 0xFFu) - 128);
    word = Q2_30::from_raw(detail::add_saturate(word.raw(), dw));
  }

  // Renormalisation, one Newton step on 1/|q| from 1: q <- q - q (|q|^2 - 1)/2
  // at 2^-38, run every kRenormInterval steps (and after every large step);
  // the drift bound between two runs is in the file comment.
  constexpr void renormalise() {
    using detail::mul_wide;
    const std::int32_t w = q_.w.raw(), x = q_.x.raw(), y = q_.y.raw(), z = q_.z.raw();
    // |q|^2 - 1 at 2^-60, and 2 q.r at 2^-68 for the residual r (to first
    // order: |r|^2 < 2^-74 is dropped).
    const std::int64_t sq =
        mul_wide(w, w) + mul_wide(x, x) + mul_wide(y, y) + mul_wide(z, z) - (std::int64_t{1} << 60);
    const std::int64_t qr = mul_wide(w, residual_[0]) + mul_wide(x, residual_[1]) +
                            mul_wide(y, residual_[2]) + mul_wide(z, residual_[3]);
    // eps = |q|^2 - 1 at 2^-40; clamp sq first so sq 2^8 cannot overflow.
    constexpr std::int64_t limit = std::int64_t{1} << 50;
    const std::int64_t sq_c = sq > limit ? limit : (sq < -limit ? -limit : sq);
    const std::int64_t eps =
        detail::shift_right_half_away<std::int64_t>(sq_c * kResidualOne + 2 * qr, 28);
    if (eps > (std::int64_t{1} << 28) || eps < -(std::int64_t{1} << 28)) {
      normalise_exactly();  // |q|^2 off by > 2^-12: never after a valid step
      return;
    }
    // q <- q + q (x) (-eps/2, 0): eps/2 at 2^-41, so shift 41 - 8 = 33.
    add_increment(static_cast<std::int32_t>(-eps), 0, 0, 0, 33, Frame::body);
  }

  // q / |q| with |q| from an exact integer square root; zero gives identity.
  // Clears the residual. Configuration time and fault recovery only.
  constexpr void normalise_exactly() {
    for (std::int8_t& r : residual_) r = 0;
    // Only the direction matters: halve an input whose |q|^2 could reach
    // 4 * 2^62 (any component at 2^30 or beyond), so the sum fits int64.
    std::int32_t c[4] = {q_.w.raw(), q_.x.raw(), q_.y.raw(), q_.z.raw()};
    bool large = false;
    for (std::int32_t v : c)
      large = large || v >= (std::int32_t{1} << 30) || v <= -(std::int32_t{1} << 30);
    if (large) {
      for (std::int32_t& v : c) v = detail::shift_right_floor<std::int32_t>(v, 1);
    }
    // Small inputs: doubled (exact) until the largest |c_j| is in [2^29,
    // 2^30], so r below has 30 or more significant bits and its rounding
    // costs at most 2^-30 of |q|. (Unscaled, raw (3, 0, 0, 1) gave r =
    // round(sqrt(10)) = 3 and |q| = 1.054.) A unit q's largest component is
    // at least 1/2 = 2^29 raw: unchanged.
    std::uint32_t m = 0;
    for (std::int32_t v : c) m = detail::abs_u32(v) > m ? detail::abs_u32(v) : m;
    if (m == 0) {
      q_ = Quat<Q2_30>::identity();
      return;
    }
    while (m < (std::uint32_t{1} << 29)) {  // at most 29 times; |v| <= m < 2^29 before each
      m *= 2;
      for (std::int32_t& v : c) v *= 2;
    }
    // |c_j| <= 2^30, so n2 <= 2^62.
    std::uint64_t n2 = 0;
    for (std::int32_t v : c) n2 += detail::mul_wide_u(detail::abs_u32(v), detail::abs_u32(v));
    // |q| = r 2^-30 with r = sqrt(n2) rounded, in [2^29, 2^31]; the
    // quotients |c_j| 2^30 / r are at most 2^30 (+ 1/2), so fit 32 bits.
    const auto r = static_cast<std::uint32_t>(isqrt64_rounded(n2));
    auto scaled = [r](std::int32_t cj) {
      const std::int64_t num = std::int64_t{cj} * (std::int64_t{1} << 30);  // |num| <= 2^60
      return Q2_30::from_raw(detail::saturate<std::int32_t>(detail::div_half_away_64_u32(num, r)));
    };
    q_ = {scaled(c[0]), scaled(c[1]), scaled(c[2]), scaled(c[3])};
  }

  // Bits of state kept below the Q2.30 LSB.
  static constexpr int kResidualBits = 8;
  static constexpr std::int64_t kResidualOne = std::int64_t{1} << kResidualBits;
  // Series steps between renormalisations (see renormalise).
  static constexpr std::uint8_t kRenormInterval = 16;

  Quat<Q2_30> q_ = Quat<Q2_30>::identity();
  std::int8_t residual_[4] = {};  ///< sub-LSB part of q_, in 2^-38 units
  std::uint32_t k_mantissa_ = 0;  ///< raw-path scale k = mantissa 2^-shift; 0: none set
  std::int16_t k_shift_ = 0;
  std::uint8_t renorm_countdown_ = 0;  ///< steps until the next renormalisation
  std::uint32_t clipped_samples_ = 0;
};

}  // namespace sora
