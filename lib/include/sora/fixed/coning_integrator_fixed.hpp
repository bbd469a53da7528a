// SPDX-License-Identifier: MIT
// sora — the higher-order SORA step in fixed point (Q2.30 attitude), from
// raw 16-bit gyro counts or from 32-bit Q rates.
//
// Same rules, timing, start-up, gap and spacing-change behaviour as
// ConingIntegrator<T, Order> (sora/coning_integrator.hpp, docs/coning.md);
// the exp-map step is SoraIntegratorFixed's own, through
// apply_scaled_rotation_vector.
//
// Arithmetic (docs/coning.md, sec. 5, which has the derivation and the
// bounds): the difference form of sora/coning_rule.hpp on integer
// numerators over the common denominators 24 and 20160,
//   phi / s = v_new + L / 24 + s X / 20160         (s: k, or dt 2^-F),
// L and X exact for raw counts; for Q rates the linear part is exact and the
// commutation term (small: ~2^-8 of the rate at 2000 deg/s and 1 kHz) takes
// operands rounded to 30 and 21 bits. Every drop of bits rounds to nearest
// (sora/fixed/rounding.hpp). For a constant rate the step is the
// single-sample one bit for bit. The per-update cost and state are counted
// in docs/coning.md, sec. 5 ("Cost"), and measured in docs/benchmark.md.
#pragma once

#include "sora/detail/require_cxx17.hpp"  // first: a clear error below C++17

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "sora/coning_rule.hpp"
#include "sora/detail/compiler.hpp"
#include "sora/fixed/fixed_scale.hpp"
#include "sora/fixed/int_bits.hpp"
#include "sora/fixed/integrator_fixed.hpp"
#include "sora/fixed/mul_wide.hpp"
#include "sora/fixed/q.hpp"
#include "sora/fixed/rounding.hpp"
// The integer rule tables and cross products (implementation, below the API).
#include "sora/fixed/coning_integrator_fixed_impl.hpp"
#include "sora/quat.hpp"
#include "sora/status.hpp"
#include "sora/vec3.hpp"

namespace sora {

template <int Order>
class ConingIntegratorFixed {
  static_assert(Order >= 1 && Order <= 4, "ConingIntegratorFixed: Order is 1, 2, 3 or 4");

 public:
  // The members below are the integrator contract (sora/integrator_contract.hpp,
  // which states units and every status once); comments here add what is
  // particular to this integrator.
  using Scalar = Q2_30;
  using Dt = FixedScale;
  static constexpr int order = Order;
  using RawScale = FixedScale;
  /// As SoraIntegratorFixed, for the interval's rotation vector.
  static constexpr double max_step_angle_rad = SoraIntegratorFixed::max_step_angle_rad;
  static constexpr double series_limit_sq_rad2 = SoraIntegratorFixed::series_limit_sq_rad2;

  /// Starts at the identity attitude with an empty history.
  constexpr ConingIntegratorFixed() = default;
  /// Starts at q0 normalised (as SoraIntegratorFixed) with an empty history.
  explicit constexpr ConingIntegratorFixed(const Quat<Q2_30>& q0) : base_(q0) {}

  /// Sets the attitude (as SoraIntegratorFixed::reset) and empties the history.
  constexpr void reset(const Quat<Q2_30>& q0 = Quat<Q2_30>::identity()) {
    base_.reset(q0);
    mark_gap();
  }
  template <typename T>
  constexpr void reset_to(const Quat<T>& q0) {
    reset(SoraIntegratorFixed::to_fixed(q0));
  }
  /// Replaces the attitude, keeping the history (see ConingIntegrator).
  constexpr void set_orientation(const Quat<Q2_30>& q) { base_.reset(q); }
  template <typename T>
  constexpr void set_orientation_to(const Quat<T>& q) {
    base_.reset_to(q);
  }

  /// Attitude at the newest sample's time, body -> reference.
  constexpr const Quat<Q2_30>& orientation() const { return base_.orientation(); }
  template <typename T>
  constexpr Quat<T> orientation_as() const {
    return base_.template orientation_as<T>();
  }

  /// Samples in the history (0 .. Order - 1, or 1 for Order 1).
  constexpr int history_size() const { return count_; }
  /// Forgets the history; the next sample starts a new one (not integrated).
  constexpr void mark_gap() {
    count_ = 0;
    mode_ = Mode::none;
  }

  static constexpr RawScale make_raw_scale(double rad_per_lsb) {
    return SoraIntegratorFixed::make_raw_scale(rad_per_lsb);
  }
  static constexpr RawScale make_raw_scale(FixedScale k) { return k; }
  /// Sets k (rad per count per sample). Returns ok, or invalid_argument for
  /// an invalid scale or one above about 0.6 rad per count (a single count
  /// turning over half a radian per sample; the bound keeps the cross
  /// term's shift non-negative); every k < 0.5 is accepted. Nothing changes
  /// on error. A new scale keeps only the newest raw sample (the spacing
  /// changed).
  [[nodiscard]] constexpr Status set_raw_scale(const FixedScale& k) {
    if (!k.valid()) return Status::invalid_argument;
    // kx = k 2^30 / 20160 = (m / 20160) 2^(30 - s): the mantissa m 2^15 /
    // 20160 lies in [2^30 * 1.6, 2^31 * 1.6): one more halving brings it
    // into [2^30, 2^31). Config time: a 64-bit division is fine here.
    std::uint64_t num = std::uint64_t{k.mantissa} << 15;
    std::uint64_t mx = (num + 10080) / 20160;
    std::int32_t sx = k.shift + 15 - 30;
    while (mx >= (std::uint64_t{1} << 31)) {
      mx = (mx + 1) >> 1;
      --sx;
    }
    // The cross term shifts X_r kx right by sx - xdown, xdown <= 14 for
    // raw X < 2^44 kept to 30 bits: sx >= 16 holds for every k < 2^-1.
    if (sx < 16) return Status::invalid_argument;
    SORA_TRY(base_.set_raw_scale(k));
    kx_ = {static_cast<std::uint32_t>(mx), sx};
    if (mode_ == Mode::raw) keep_newest_only();
    return Status::ok;
  }
  constexpr FixedScale raw_scale() const { return base_.raw_scale(); }

  /// One raw body-frame sample. Returns ok; failed_precondition without a
  /// scale; out_of_range past max_step_angle_rad (nothing changes on
  /// either); data_loss when the new sample is clipped (still used, counted).
  [[nodiscard]] Status update_raw(const Vec3<std::int16_t>& raw) {
    return update_raw_in(raw, Frame::body);
  }
  /// As update_raw(), for counts of a reference-frame rate (q' = 1/2 w q):
  /// the rotation vector composes on the left and its commutation term X
  /// changes sign (docs/coning.md). Switching frames restarts the history.
  [[nodiscard]] Status update_raw_reference(const Vec3<std::int16_t>& raw) {
    return update_raw_in(raw, Frame::reference);
  }

  /// One body-frame rate (rad/s, any Q format with int32 storage) taken
  /// dt_s after the previous one. Returns ok; invalid_argument for an
  /// invalid dt_s (dt <= 0 cannot be represented); out_of_range past
  /// max_step_angle_rad, or when the commutation term cannot be represented
  /// (it exceeds 2^32 units of the rate format: steps of many radians,
  /// where no coning rule means anything). Nothing changes on error (the
  /// sample is not stored either). A dt_s different from the previous one
  /// (mantissa or shift) keeps only the previous sample: the interval is
  /// integrated with the 2-point rule at its true length and the order
  /// ramps up again. A different Q format, or raw samples, start a new
  /// history (different units).
  template <int F>
  [[nodiscard]] Status update(const Vec3<Q<std::int32_t, F>>& rate_rad_s, FixedScale dt_s) {
    return update_rate_in({rate_rad_s.x.raw(), rate_rad_s.y.raw(), rate_rad_s.z.raw()}, F, dt_s,
                          Frame::body);
  }
  /// As update(), for a rate expressed in the reference frame.
  template <int F>
  [[nodiscard]] Status update_reference(const Vec3<Q<std::int32_t, F>>& rate_rad_s,
                                        FixedScale dt_s) {
    return update_rate_in({rate_rad_s.x.raw(), rate_rad_s.y.raw(), rate_rad_s.z.raw()}, F, dt_s,
                          Frame::reference);
  }

  constexpr std::uint32_t clipped_samples() const { return clipped_samples_; }

 private:
  enum class Mode : std::uint8_t { none, raw, rate };
  using Sample = std::int32_t[3];

  // History layout as in ConingIntegrator: the count_ stored samples sit
  // right-aligned below the last slot, samples_[kNew - count_ .. kNew - 1],
  // oldest first; samples_[kNew] is scratch for the incoming one, so a
  // step's window is contiguous and a failed step moves nothing.
  static constexpr int kNew = Order > 1 ? Order - 1 : 1;

  constexpr void keep_newest_only() {
    if (count_ > 0) count_ = 1;  // the newest is already at kNew - 1
  }

  constexpr void commit_new_sample() {
    if constexpr (Order == 1) {
      SORA_DETAIL_UNROLL
      for (int a = 0; a < 3; ++a) samples_[0][a] = samples_[kNew][a];
      count_ = 1;
    } else {
      SORA_DETAIL_UNROLL
      for (int i = 0; i < kNew; ++i) {
        SORA_DETAIL_UNROLL
        for (int a = 0; a < 3; ++a) samples_[i][a] = samples_[i + 1][a];
      }
      if (count_ < kNew) ++count_;
    }
  }

  // The common part of both entries, after the stream checks (which may
  // have shortened count_ from saved_count): v into the scratch slot, the
  // interval integrated if there is a history, and v committed. On error
  // the history is as it was (saved_count restored, nothing moved).
  template <typename Step>
  Status take_sample(std::int32_t x, std::int32_t y, std::int32_t z, std::uint8_t saved_count,
                     Step step) {
    samples_[kNew][0] = x;
    samples_[kNew][1] = y;
    samples_[kNew][2] = z;
    if (count_ > 0) {
      const Status s = step();
      if (s != Status::ok) {
        count_ = saved_count;
        return s;
      }
    }
    commit_new_sample();
    return Status::ok;
  }

  Status update_raw_in(const Vec3<std::int16_t>& raw, Frame frame) {
    const FixedScale k = base_.raw_scale();
    if (!k.valid()) return Status::failed_precondition;
    const std::uint8_t saved_count = count_;
    if (mode_ != Mode::raw || frame != frame_) count_ = 0;
    SORA_TRY(take_sample(raw.x, raw.y, raw.z, saved_count, [&] { return step_raw(k, frame); }));
    mode_ = Mode::raw;
    frame_ = frame;
    if (is_clipped_sample(raw.x) || is_clipped_sample(raw.y) || is_clipped_sample(raw.z)) {
      ++clipped_samples_;
      return Status::data_loss;
    }
    return Status::ok;
  }

  Status update_rate_in(const Sample& rate, int f, FixedScale dt, Frame frame) {
    if (!dt.valid()) return Status::invalid_argument;
    const std::uint8_t saved_count = count_;
    if (mode_ != Mode::rate || frame != frame_ || f != rate_f_) {
      count_ = 0;
    } else if (dt.mantissa != dt_.mantissa || dt.shift != dt_.shift) {
      keep_newest_only();
    }
    SORA_TRY(take_sample(rate[0], rate[1], rate[2], saved_count,
                         [&] { return step_rate(f, dt, frame); }));
    mode_ = Mode::rate;
    frame_ = frame;
    rate_f_ = static_cast<std::int8_t>(f);
    dt_ = dt;
    return Status::ok;
  }

  // The held older sample (Order 1, SORA) times the scale mantissa m.
  Status step_held(std::uint32_t m, int p_shift, Frame frame) {
    const Sample& v = samples_[kNew - 1];
    const auto mi = static_cast<std::int32_t>(m);
    const std::int64_t p[3] = {detail::mul_wide(v[0], mi), detail::mul_wide(v[1], mi),
                               detail::mul_wide(v[2], mi)};
    return base_.apply_scaled_rotation_vector(p, p_shift, frame);
  }

  // Calls step(std::integral_constant<int, n>) for the window's point
  // count n = min(count_ + 1, Order), 2..Order (Order >= 2): the rules are
  // compiled per n, so the steady state runs straight-line code.
  template <typename Step>
  Status with_points(Step step) const {
    switch (count_ + 1 < Order ? count_ + 1 : Order) {
      case 2:
        return step(std::integral_constant<int, 2>{});
      case 3:
        return step(std::integral_constant < int, Order >= 3 ? 3 : 2 > {});
      default:
        return step(std::integral_constant<int, Order>{});
    }
  }

  Status step_raw(FixedScale k, Frame frame) {
    if constexpr (Order == 1) {
      return step_held(k.mantissa, k.shift, frame);  // update_raw(older) exactly
    } else {
      return with_points([&](auto n) { return step_raw_n<decltype(n)::value>(k, frame); });
    }
  }

  Status step_rate(int f, FixedScale dt, Frame frame) {
    if constexpr (Order == 1) {
      return step_held(dt.mantissa, f + dt.shift, frame);  // SoraIntegratorFixed::update(older)
    } else {
      return with_points([&](auto n) { return step_rate_n<decltype(n)::value>(f, dt, frame); });
    }
  }

  // Counts: the window itself is the integer input (|v| <= 2^15, |d| <= 2^16).
  template <int N>
  Status step_raw_n(FixedScale k, Frame frame) {
    constexpr detail::ConingIntRule r = detail::coning_int_rule<N>;
    const Sample* v = &samples_[kNew + 1 - N];
    const Sample& vn = v[N - 1];
    std::int32_t d[static_cast<std::size_t>(N - 1)][3];
    SORA_DETAIL_UNROLL
    for (int i = 0; i + 1 < N; ++i) {
      SORA_DETAIL_UNROLL
      for (int a = 0; a < 3; ++a) d[i][a] = v[i][a] - vn[a];
    }
    // L = sum B_i d_i: sum |B| <= 25, so |L| < 2^21.
    std::int64_t lin[3];
    SORA_DETAIL_UNROLL
    for (int a = 0; a < 3; ++a) {
      std::int32_t l = 0;
      SORA_DETAIL_UNROLL
      for (int i = 0; i + 1 < N; ++i) l += r.b[i] * d[i][a];
      lin[a] = l;
    }
    // X = v_new x G d + B, exact: G d < 1708 * 2^16, |X| < 2^44 here.
    std::int32_t gd[3] = {0, 0, 0};
    SORA_DETAIL_UNROLL
    for (int a = 0; a < 3; ++a) {
      SORA_DETAIL_UNROLL
      for (int i = 0; i + 1 < N; ++i) gd[a] += r.g[i] * d[i][a];
    }
    std::int64_t x[3];
    std::int64_t xb[3];
    detail::cross_mul_wide(vn, gd, x);
    detail::coning_pair_terms<N>(d, xb);
    SORA_DETAIL_UNROLL
    for (int a = 0; a < 3; ++a) x[a] += xb[a];
    // X = X_r 2^xdown, times kx = k 2^30 / 20160 (2^-sx): at 2^-30 counts.
    const int xdown = detail::drop_to_bits(detail::max_abs3(x), 30);
    return finish<30, true>(vn, lin, 0, x, xdown, kx_.mantissa, kx_.shift - xdown, k.mantissa,
                            k.shift, frame);
  }

  // Q rates (|v| <= 2^31). The linear part and G d from the full rates,
  // exactly; v_new x G d from both rounded to 30 significant bits; the
  // pair terms (second order in the differences, the smallest part) from
  // the exact differences rounded to 21 bits at their own power of two.
  template <int N>
  Status step_rate_n(int f, FixedScale dt, Frame frame) {
    constexpr detail::ConingIntRule r = detail::coning_int_rule<N>;
    const Sample* v = &samples_[kNew + 1 - N];
    const Sample& vn = v[N - 1];
    // L = sum b_i v_i - bsum v_new, exact: |L| <= 25 * 2^32 < 2^36.7.
    // G d = sum g_i v_i - gsum v_new, exact: |G d| <= 1708 * 2^32 < 2^42.8.
    std::int64_t lin[3];
    std::int64_t gd[3];
    std::int64_t dw[static_cast<std::size_t>(N - 1)][3];  // |d| <= 2^32
    std::uint64_t dmax = 0;
    SORA_DETAIL_UNROLL
    for (int a = 0; a < 3; ++a) {
      std::int64_t l = -detail::mul_wide(r.bsum, vn[a]);
      std::int64_t g = -detail::mul_wide(r.gsum, vn[a]);
      SORA_DETAIL_UNROLL
      for (int i = 0; i + 1 < N; ++i) {
        l += detail::mul_wide(r.b[i], v[i][a]);
        g += detail::mul_wide(r.g[i], v[i][a]);
        dw[i][a] = std::int64_t{v[i][a]} - vn[a];
        if (detail::abs_u64(dw[i][a]) > dmax) dmax = detail::abs_u64(dw[i][a]);
      }
      lin[a] = l;
      gd[a] = g;
    }
    const std::int64_t vn64[3] = {vn[0], vn[1], vn[2]};
    const int ldown = detail::drop_to_bits(detail::max_abs3(lin), 30);         // <= 7
    const int ev = detail::drop_to_bits(detail::max_abs3(vn64), 30);           // <= 2
    const int eg = detail::drop_to_bits(detail::max_abs3(gd), 30);             // <= 13
    const int ed = detail::drop_to_bits(dmax, detail::kConingWindowBits + 1);  // <= 13
    std::int32_t vs[3];
    std::int32_t gs[3];
    std::int32_t ds[static_cast<std::size_t>(N - 1)][3];
    SORA_DETAIL_UNROLL
    for (int a = 0; a < 3; ++a) {
      // Rounded to nearest: |v_new 2^-ev|, |G d 2^-eg| <= 2^30, |d 2^-ed| <= 2^20.
      vs[a] = detail::shift_right_half_up_64to32_lt32(vn[a], ev);
      gs[a] = detail::shift_right_half_up_64to32_lt32(gd[a], eg);
      SORA_DETAIL_UNROLL
      for (int i = 0; i + 1 < N; ++i)
        ds[i][a] = detail::shift_right_half_up_64to32_lt32(dw[i][a], ed);
    }
    // X at the unit 2^ex: v_new x G d (< 2^61) at 2^(ev + eg), B (< 2^50)
    // at 2^(2 ed); the sum < 2^61.1.
    std::int64_t xa[3];
    std::int64_t xb[3];
    detail::cross_mul_wide(vs, gs, xa);
    detail::coning_pair_terms<N>(ds, xb);
    const int ex = ev + eg >= 2 * ed ? ev + eg : 2 * ed;
    std::int64_t x[3];
    SORA_DETAIL_UNROLL
    for (int a = 0; a < 3; ++a) {
      x[a] = detail::shift_right_half_up_64_lt32(xa[a], ex - ev - eg) +
             detail::shift_right_half_up_64_lt32(xb[a], ex - 2 * ed);  // shifts <= 26
    }
    const int xdown = detail::drop_to_bits(detail::max_abs3(x), 30);
    // s / 20160 for s = dt 2^-F: kxm = round(dt_m 2^46 / 20160 / 2^32)
    // = dt_m 2^14 / 20160 in [2^29.7, 2^30.7). The cross term at 2^-27
    // rate units is X_r 2^(xdown + ex) kxm 2^(-14 - dt_shift - F + 27).
    constexpr std::uint32_t inv20160_2p46 = 3490513104u;  // round(2^46 / 20160)
    const auto kxm = static_cast<std::uint32_t>(
        (detail::mul_wide_u(dt.mantissa, inv20160_2p46) + (std::uint64_t{1} << 31)) >> 32);
    const int xshift = dt.shift + f - 13 - xdown - ex;
    return finish<27, false>(vn, lin, ldown, x, xdown, kxm, xshift, dt.mantissa, f + dt.shift,
                             frame);
  }

  // c = v_new 2^S + L 2^S / 24 +- cross, at 2^-S input units (|c| < 2^60.6:
  // v_new 2^S <= 2^58, the L part <= 2^59.1, the cross part < 2^59),
  // rounded to 31 significant bits, times the scale mantissa m: phi =
  // p 2^-(p_shift + S - down). lin: L exactly; L is rounded by ldown bits
  // first (to 30 bits). x: X exactly, rounded by xdown bits, then times kxm and shifted
  // right by xshift (left if negative, when it fits).
  // Raw: L needs no rounding (|L| < 2^21, ldown = 0) and xshift >= 2
  // (set_raw_scale), so those steps fold away.
  template <int S, bool kRaw>
  SORA_DETAIL_ALWAYS_INLINE Status finish(const Sample& vn, const std::int64_t (&lin)[3], int ldown,
                                          const std::int64_t (&x)[3], int xdown, std::uint32_t kxm,
                                          int xshift, std::uint32_t m, int p_shift, Frame frame) {
    // round(2^31 / 3): L_r it <= 2^30 * 2^29.4; L 2^S / 24 = L_r it 2^(ldown + S - 34).
    constexpr std::int32_t inv3_2p31 = 715827883;
    const int lshift = kRaw ? 34 - S : 34 - S - ldown;  // raw: 4 (ldown = 0); rate: 7 - ldown >= 0
    // A cross term of 2^59 or more (at the rate path's 2^-27 units, 2^32
    // rate units) cannot be represented next to the rate: out_of_range.
    constexpr std::int64_t cross_limit = std::int64_t{1} << 59;
    if (!kRaw && xshift < 0) {
      // Only at absurd spacings (see update()): each X_r kx must fit 2^59 once scaled up.
      SORA_DETAIL_UNROLL
      for (int a = 0; a < 3; ++a) {
        const std::int64_t xk = detail::mul_wide(
            detail::shift_right_half_up_64to32_lt32(x[a], xdown), static_cast<std::int32_t>(kxm));
        if (xk != 0 &&
            (xshift < -59 || detail::abs_u64(xk) >= (std::uint64_t{1} << (59 + xshift)))) {
          return Status::out_of_range;
        }
      }
    }
    std::int64_t c[3];
    SORA_DETAIL_UNROLL
    for (int a = 0; a < 3; ++a) {
      const std::int32_t lr =
          kRaw ? static_cast<std::int32_t>(lin[a])
               : detail::shift_right_half_up_64to32_lt32(lin[a], ldown);  // |.| <= 2^30
      const std::int64_t lpart =
          detail::shift_right_half_up_64_lt32(detail::mul_wide(lr, inv3_2p31), lshift);
      const std::int32_t xr = detail::shift_right_half_up_64to32_lt32(x[a], xdown);  // |.| <= 2^30
      const std::int64_t xk = detail::mul_wide(xr, static_cast<std::int32_t>(kxm));  // < 2^61
      const std::int64_t crs = detail::scale_pow2_half_up_64(xk, xshift);
      if (crs >= cross_limit || crs <= -cross_limit) return Status::out_of_range;
      // Reference frame: the commutation term changes sign.
      c[a] = std::int64_t{vn[a]} * (std::int64_t{1} << S) + lpart +
             (frame == Frame::reference ? -crs : crs);
    }
    const std::uint64_t cmax = detail::max_abs3(c);
    if (cmax == 0) return Status::ok;  // no rotation
    // The fewest bits dropped with |c 2^-down| <= 2^31 (so a c of exactly
    // 2^(31 + down), e.g. a rate of -2^31, keeps the other components' 31st
    // bit: the constant-rate step stays the single-sample one bit for bit).
    // |c| < 2^60.6: down <= 30.
    const int down = detail::drop_to_bits(cmax - 1, 31);
    std::int64_t p[3];
    SORA_DETAIL_UNROLL
    for (int a = 0; a < 3; ++a) {
      // |c_r| <= 2^31 and m < 2^31: |p| < 2^62, formed as an unsigned product.
      const std::uint64_t mag = detail::mul_wide_u(
          detail::shift_right_half_away_u64to32_lt32(detail::abs_u64(c[a]), down), m);
      p[a] = c[a] < 0 ? -static_cast<std::int64_t>(mag) : static_cast<std::int64_t>(mag);
    }
    return base_.apply_scaled_rotation_vector(p, p_shift + S - down, frame);
  }

  SoraIntegratorFixed base_{};
  std::int32_t samples_[static_cast<std::size_t>(kNew) + 1][3] = {};  ///< see kNew
  FixedScale kx_{};                                                   ///< k 2^30 / 20160 (raw path)
  FixedScale dt_{};                                                   ///< spacing of a rate history
  std::uint8_t count_ = 0;
  Mode mode_ = Mode::none;
  Frame frame_ = Frame::body;
  std::int8_t rate_f_ = 0;  ///< Q format of a rate history
  std::uint32_t clipped_samples_ = 0;
};

}  // namespace sora
