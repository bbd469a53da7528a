// SPDX-License-Identifier: MIT
// sora — the higher-order SORA step in fixed point (Q2.30 attitude), from
// raw 16-bit gyro counts or from 32-bit Q rates.
//
// Same rules, timing, start-up, gap and spacing-change behaviour as
// ConingIntegrator<T, Order> (sora/coning_integrator.hpp, docs/coning.md);
// the exp-map step is SoraIntegratorFixed's own, through
// apply_scaled_rotation_vector.
//
// Arithmetic (docs/coning.md, sec. 5). For a window v_0 .. v_new (oldest
// first) in the input's units, with d_i = v_i - v_new and the difference
// form of sora/coning_rule.hpp on the integer numerators over the common
// denominators 24 and 20160:
//   phi / s = v_new + L / 24 + s X / 20160         (s: k, or dt 2^-F)
//   L = sum_i B_i d_i
//   X = v_new x (sum_i G_i d_i) + B,  B = sum C_ij d_i x d_j
// with B evaluated as one cross product (coning_pair_terms below).
// Raw counts (|v| <= 2^15): L (< 2^21) and X (< 2^44) are exact integers.
// Q rates (|v| <= 2^31): L and G d are exact in int64 (< 2^36.7, 2^42.8);
// v_new x G d takes both rounded to 30 significant bits, and B the exact
// differences rounded to 21 bits at their own power of two (B is second
// order in the differences, the smallest part). The commutation term is
// itself small (|s X / 20160| is at most ~0.3 theta |v| for a step of theta
// rad, 2^-8 |v| at 2000 deg/s and 1 kHz), so these roundings stay at or
// below phi's own 31-bit rounding; the linear part keeps the full rates.
// c = phi / s is then formed in int64 at 2^-S input units (S = 30 raw,
// 27 rate): v_new 2^S exactly; L 2^S / 24 from L rounded to 30 significant
// bits times round(2^31 / 3) (relative error 2^-30); s X 2^S / 20160 from X
// rounded to 30 significant bits times a 31-bit mantissa of s / 20160.
// Every drop of bits rounds to nearest. c is rounded to the fewest bits
// that leave |c| <= 2^31, multiplied by the scale's mantissa (exact,
// < 2^62) and handed over as
// mantissa * 2^-shift. For a constant rate d = 0, L = X = 0, and c is
// v_new 2^S: the step is the single-sample one bit for bit.
//
// Cost per update beyond the single-sample step (Order 4, steady state,
// straight-line code with the weights folded in; measured in
// docs/benchmark.md): counts: 9 subtractions, 18 small multiplies for L and
// sum G d, 9 for the pair factors, 2 cross products (12 32 x 32 -> 64
// products), 3 + 3 + 3 64-bit products for L / 24, the cross scale and the
// scale mantissa, two bit-length searches. Q rates add 24 64-bit products
// for the exact L and G d, two more bit-length searches and fifteen
// roundings. State: Order - 1 samples (12 bytes each), one scratch slot,
// the cross scale, the spacing, a count.
#pragma once

#include "sora/detail/require_cxx17.hpp"  // first: a clear error below C++17

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "sora/coning_rule.hpp"
#include "sora/fixed/fixed_scale.hpp"
#include "sora/fixed/integrator_fixed.hpp"
#include "sora/fixed/mul_wide.hpp"
#include "sora/fixed/q.hpp"
#include "sora/quat.hpp"
#include "sora/status.hpp"
#include "sora/vec3.hpp"

// Full unrolling of the short per-sample loops (components, window
// samples): GCC -O2 keeps them as loops and spills their 64-bit values.
#if defined(__GNUC__)
#define SORA_DETAIL_UNROLL _Pragma("GCC unroll 4")
#else
#define SORA_DETAIL_UNROLL
#endif

namespace sora {

namespace detail {

// Integer numerators of one rule's difference form: B over 24, G and C
// over 20160 (sora/coning_rule.hpp; exact: every denominator divides these).
struct ConingIntRule {
  std::int32_t b[3] = {};
  std::int32_t bsum = 0;  ///< sum of b: L = sum b_i v_i - bsum v_new
  std::int32_t g[3] = {};
  std::int32_t c01 = 0, c02 = 0, c12 = 0;
  std::int32_t gsum = 0;       ///< sum of g: sum G d = sum g_i v_i - gsum v_new
  std::int32_t g_abs_sum = 0;  ///< sum |g_i|: bounds sum G d
  std::int32_t c_abs_sum = 0;  ///< |c01| + |c02|: bounds the C weights of d_0
  constexpr explicit ConingIntRule(int n) {
    const ConingRule& r = coning_rules[n - 1];
    for (int i = 0; i + 1 < n; ++i) {
      b[i] = static_cast<std::int32_t>(r.b[i].num * (24 / r.b[i].den));
      bsum += b[i];
      const ConingRational gi = coning_g(r, i);
      g[i] = static_cast<std::int32_t>(gi.num * (20160 / gi.den));
      gsum += g[i];
      g_abs_sum += g[i] < 0 ? -g[i] : g[i];
    }
    auto c = [&](int i, int j) {
      return static_cast<std::int32_t>(r.c[i][j].num * (20160 / r.c[i][j].den));
    };
    if (n >= 3) c01 = c(0, 1);
    if (n == 4) {
      c02 = c(0, 2);
      c12 = c(1, 2);
    }
    c_abs_sum = (c01 < 0 ? -c01 : c01) + (c02 < 0 ? -c02 : c02);
  }
};

template <int N>
inline constexpr ConingIntRule coning_int_rule{N};

// Window entries are bounded by 2^19 (so d by 2^20) for the integer code
// below: every sum that stays in 32 bits is checked here, for every rule.
inline constexpr int kConingWindowBits = 19;
template <int N>
constexpr bool coning_int_rule_fits() {
  constexpr ConingIntRule r{N};
  constexpr std::int64_t d = std::int64_t{1} << (kConingWindowBits + 1);
  constexpr std::int64_t ratio = N == 4 ? coning4_pair_ratio : 0;  // the pair factor d_0 - ratio d_2
  return r.g_abs_sum * d < (std::int64_t{1} << 31) && r.c_abs_sum * d < (std::int64_t{1} << 31) &&
         (1 + ratio) * d < (std::int64_t{1} << 31);
}
static_assert(coning_int_rule_fits<2>() && coning_int_rule_fits<3>() && coning_int_rule_fits<4>(),
              "the coning rules' integer sums must fit 32 bits at the window bound");
static_assert(coning_int_rule<4>.c12 == coning4_pair_ratio * coning_int_rule<4>.c01,
              "the integer pair terms factor as in the float rule");

// a x b for 32-bit a and b, exact: each component is a difference of two
// products below 2^62 in magnitude.
SORA_DETAIL_ALWAYS_INLINE void cross_mul_wide(const std::int32_t (&a)[3], const std::int32_t (&b)[3],
                              std::int64_t (&out)[3]) {
  out[0] = mul_wide(a[1], b[2]) - mul_wide(a[2], b[1]);
  out[1] = mul_wide(a[2], b[0]) - mul_wide(a[0], b[2]);
  out[2] = mul_wide(a[0], b[1]) - mul_wide(a[1], b[0]);
}

// The commutation numerator is X = v_new x (sum G_i d_i) + B, with the
// pair terms B = sum_{i<j<n-1} C_ij d_i x d_j of the differences
// d_i = v_i - v_new (oldest first). B is an antisymmetric bilinear form in
// at most three vectors, so it is one cross product: with C = a b^T - b a^T,
//   B = (sum a_i d_i) x (sum b_i d_i),
// and for the 4-point rule a = (1, 0, -C_12 / C_01), b = (0, C_01, C_02)
// (integers: C_12 = 471 = 157 C_01, coning4_pair_ratio). Check: a_0 b_1 - a_1 b_0 = C_01,
// a_0 b_2 - a_2 b_0 = C_02, a_1 b_2 - a_2 b_1 = 157 C_01 = C_12. So
//   B = (d_0 - 157 d_2) x (C_01 d_1 + C_02 d_2)
// (3-point rule: B = (C_01 d_0) x d_1): one cross product (6 products)
// instead of two. Exact for |d| <= 2^20 (the window bound): the factors are
// below 2^27.4 and 2^26.8, their products below 2^54.2, and B itself, the
// same value as the sum of pair terms, below 2^50.0 (raw counts: 2^41.2).
template <int N>
SORA_DETAIL_ALWAYS_INLINE void coning_pair_terms(const std::int32_t (*d)[3], std::int64_t (&b)[3]) {
  constexpr ConingIntRule r = coning_int_rule<N>;
  if constexpr (N < 3) {
    SORA_DETAIL_UNROLL
    for (int k = 0; k < 3; ++k) b[k] = 0;
  } else if constexpr (N == 3) {
    const std::int32_t u[3] = {r.c01 * d[0][0], r.c01 * d[0][1], r.c01 * d[0][2]};
    cross_mul_wide(u, d[1], b);
  } else {
    constexpr auto ratio = static_cast<std::int32_t>(coning4_pair_ratio);
    std::int32_t u[3];
    std::int32_t w[3];
    SORA_DETAIL_UNROLL
    for (int k = 0; k < 3; ++k) {
      u[k] = d[0][k] - ratio * d[2][k];        // < 158 * 2^20
      w[k] = r.c01 * d[1][k] + r.c02 * d[2][k];  // < 107 * 2^20
    }
    cross_mul_wide(u, w, b);
  }
}

// Bits to drop so that a value of magnitude <= `largest` keeps `keep`
// significant bits.
constexpr int drop_to_bits(std::uint64_t largest, int keep) {
  if (largest == 0) return 0;
  const int bits = bit_length(largest);
  return bits > keep ? bits - keep : 0;
}

// Roundings of the per-sample path, by the word: a 64-bit shift by a
// run-time count is a branchy libcall-sized sequence on ARMv6-M/v7-M, and
// the counts here are known to stay below 32, so each result is built from
// the two 32-bit words (as round_up_shift_to_i32 in integrator_fixed.hpp,
// here for 0 <= s < 32, s = 0 included: (hi << 1) << (31 - s) keeps every
// shift count below 32). Ties go up (floor(x + 1/2)), as inside the
// single-sample step; magnitudes (round_shift_mag) round ties away from 0.

// floor(v 2^-s + 1/2) for 0 <= s < 32, |v| < 2^62, as int64.
constexpr std::int64_t round_up_shift_lt32(std::int64_t v, int s) {
  const std::uint64_t u = static_cast<std::uint64_t>(v) + ((std::uint32_t{1} << s) >> 1);
  const auto lo = static_cast<std::uint32_t>(u), hi = static_cast<std::uint32_t>(u >> 32);
  const std::uint32_t rlo = (lo >> s) | ((hi << 1) << (31 - s));
  const std::int32_t rhi = floor_shift(static_cast<std::int32_t>(hi), s);
  return static_cast<std::int64_t>((static_cast<std::uint64_t>(static_cast<std::uint32_t>(rhi)) << 32) | rlo);
}

// The same when the result fits int32 (only the low word is formed).
constexpr std::int32_t round_up_shift_lt32_to_i32(std::int64_t v, int s) {
  const std::uint64_t u = static_cast<std::uint64_t>(v) + ((std::uint32_t{1} << s) >> 1);
  const auto lo = static_cast<std::uint32_t>(u), hi = static_cast<std::uint32_t>(u >> 32);
  return static_cast<std::int32_t>((lo >> s) | ((hi << 1) << (31 - s)));
}

// round(|v| 2^-s), ties away from zero, for 0 <= s < 32 when it fits 32 bits.
constexpr std::uint32_t round_shift_mag(std::uint64_t mag, int s) {
  const std::uint64_t u = mag + ((std::uint32_t{1} << s) >> 1);
  const auto lo = static_cast<std::uint32_t>(u), hi = static_cast<std::uint32_t>(u >> 32);
  return (lo >> s) | ((hi << 1) << (31 - s));
}

// floor(v 2^-s + 1/2) for any s >= 0 (0 once s >= 63), |v| < 2^62. For s >=
// 32 the result fits 31 bits: floor(floor(v 2^-(s-1)) / 2 + 1/2), where the
// inner floor is the high word shifted (s >= 33) or the top 33 bits (s = 32).
constexpr std::int64_t round_up_shift_any(std::int64_t v, int s) {
  if (s < 32) return round_up_shift_lt32(v, s);
  if (s >= 63) return 0;
  const auto u = static_cast<std::uint64_t>(v);
  const auto hi = static_cast<std::int32_t>(static_cast<std::uint32_t>(u >> 32));
  const std::int64_t t = s == 32 ? floor_shift(v, 31) : std::int64_t{floor_shift(hi, s - 33)};
  return floor_shift<std::int64_t>(t + 1, 1);
}

// v 2^-s rounded as round_up_shift_any for s >= 0; v 2^-s exactly for
// s < 0, where the caller guarantees it fits.
constexpr std::int64_t scale_pow2(std::int64_t v, int s) {
  if (s >= 0) return round_up_shift_any(v, s);
  return static_cast<std::int64_t>(static_cast<std::uint64_t>(v) << -s);
}

}  // namespace detail

template <int Order>
class ConingIntegratorFixed {
  static_assert(Order >= 1 && Order <= 4, "ConingIntegratorFixed: Order is 1, 2, 3 or 4");

 public:
  using Scalar = Q2_30;
  static constexpr int order = Order;
  using RawScale = FixedScale;

  constexpr ConingIntegratorFixed() = default;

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
  /// Sets k (rad per count per sample). Returns ok, or invalid_argument for
  /// an invalid scale or one above about 0.6 rad per count (a single count
  /// turning over half a radian per sample; the bound keeps the cross
  /// term's shift non-negative); every k < 0.5 is accepted. Nothing changes
  /// on error. A new scale keeps only the newest raw sample (the spacing
  /// changed).
  [[nodiscard]] constexpr Status set_raw_scale(FixedScale k) {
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
    const Status s = base_.set_raw_scale(k);
    if (s != Status::ok) return s;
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
  [[nodiscard]] Status update(const Vec3<Q<std::int32_t, F>>& rate_rad_s,
                                        FixedScale dt_s) {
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
    const Status s = take_sample(raw.x, raw.y, raw.z, saved_count, [&] { return step_raw(k, frame); });
    if (s != Status::ok) return s;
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
    const Status s =
        take_sample(rate[0], rate[1], rate[2], saved_count, [&] { return step_rate(f, dt, frame); });
    if (s != Status::ok) return s;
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
      case 2: return step(std::integral_constant<int, 2>{});
      case 3: return step(std::integral_constant<int, Order >= 3 ? 3 : 2>{});
      default: return step(std::integral_constant<int, Order>{});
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
    const int ldown = detail::drop_to_bits(detail::max_abs3(lin), 30);  // <= 7
    const int ev = detail::drop_to_bits(detail::max_abs3(vn64), 30);     // <= 2
    const int eg = detail::drop_to_bits(detail::max_abs3(gd), 30);       // <= 13
    const int ed = detail::drop_to_bits(dmax, detail::kConingWindowBits + 1);  // <= 13
    std::int32_t vs[3];
    std::int32_t gs[3];
    std::int32_t ds[static_cast<std::size_t>(N - 1)][3];
    SORA_DETAIL_UNROLL
    for (int a = 0; a < 3; ++a) {
      // Rounded to nearest: |v_new 2^-ev|, |G d 2^-eg| <= 2^30, |d 2^-ed| <= 2^20.
      vs[a] = detail::round_up_shift_lt32_to_i32(vn[a], ev);
      gs[a] = detail::round_up_shift_lt32_to_i32(gd[a], eg);
      SORA_DETAIL_UNROLL
      for (int i = 0; i + 1 < N; ++i) ds[i][a] = detail::round_up_shift_lt32_to_i32(dw[i][a], ed);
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
      x[a] = detail::round_up_shift_lt32(xa[a], ex - ev - eg) +
             detail::round_up_shift_lt32(xb[a], ex - 2 * ed);  // shifts <= 26
    }
    const int xdown = detail::drop_to_bits(detail::max_abs3(x), 30);
    // s / 20160 for s = dt 2^-F: kxm = round(dt_m 2^46 / 20160 / 2^32)
    // = dt_m 2^14 / 20160 in [2^29.7, 2^30.7). The cross term at 2^-27
    // rate units is X_r 2^(xdown + ex) kxm 2^(-14 - dt_shift - F + 27).
    constexpr std::uint32_t inv20160_2p46 = 3490513104u;  // round(2^46 / 20160)
    const auto kxm = static_cast<std::uint32_t>(
        (detail::mul_wide_u(dt.mantissa, inv20160_2p46) + (std::uint64_t{1} << 31)) >> 32);
    const int xshift = dt.shift + f - 13 - xdown - ex;
    return finish<27, false>(vn, lin, ldown, x, xdown, kxm, xshift, dt.mantissa, f + dt.shift, frame);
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
                          const std::int64_t (&x)[3], int xdown, std::uint32_t kxm, int xshift,
                          std::uint32_t m, int p_shift, Frame frame) {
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
        const std::int64_t xk = detail::mul_wide(detail::round_up_shift_lt32_to_i32(x[a], xdown),
                                                 static_cast<std::int32_t>(kxm));
        if (xk != 0 && (xshift < -59 || detail::abs_u64(xk) >= (std::uint64_t{1} << (59 + xshift)))) {
          return Status::out_of_range;
        }
      }
    }
    std::int64_t c[3];
    SORA_DETAIL_UNROLL
    for (int a = 0; a < 3; ++a) {
      const std::int32_t lr = kRaw ? static_cast<std::int32_t>(lin[a])
                                   : detail::round_up_shift_lt32_to_i32(lin[a], ldown);  // |.| <= 2^30
      const std::int64_t lpart = detail::round_up_shift_lt32(detail::mul_wide(lr, inv3_2p31), lshift);
      const std::int32_t xr = detail::round_up_shift_lt32_to_i32(x[a], xdown);  // |.| <= 2^30
      const std::int64_t xk = detail::mul_wide(xr, static_cast<std::int32_t>(kxm));  // < 2^61
      const std::int64_t crs = detail::scale_pow2(xk, xshift);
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
      const std::uint64_t mag = detail::mul_wide_u(detail::round_shift_mag(detail::abs_u64(c[a]), down), m);
      p[a] = c[a] < 0 ? -static_cast<std::int64_t>(mag) : static_cast<std::int64_t>(mag);
    }
    return base_.apply_scaled_rotation_vector(p, p_shift + S - down, frame);
  }

  SoraIntegratorFixed base_{};
  std::int32_t samples_[static_cast<std::size_t>(kNew) + 1][3] = {};  ///< see kNew
  FixedScale kx_{};                          ///< k 2^30 / 20160 (raw path)
  FixedScale dt_{};                          ///< spacing of a rate history
  std::uint8_t count_ = 0;
  Mode mode_ = Mode::none;
  Frame frame_ = Frame::body;
  std::int8_t rate_f_ = 0;  ///< Q format of a rate history
  std::uint32_t clipped_samples_ = 0;
};

}  // namespace sora
