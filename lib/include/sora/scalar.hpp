// SPDX-License-Identifier: MIT
// sora — freestanding scalar math for float and double: sqrt, sin/cos, atan2.
//
// The core links with -nostdlib, so it cannot call libm. These are small,
// constexpr, branch-light implementations that are accurate to about 1 ulp over
// the ranges the core uses (tested against libm in tests/scalar_test.cpp).
//
// Edge behaviour (all functions):
//   * NaN in -> NaN out. Nothing here traps or sets errno.
//   * sqrt(x < 0) = NaN, sqrt(+0) = +0, sqrt(-0) = -0, sqrt(+inf) = +inf.
//   * sin/cos(+-inf) = NaN. The argument reduction is accurate for
//     |x| <= 2^19 * pi/2 (double) and 2^11 * pi/2 (float); beyond that the
//     result stays in [-1, 1] but loses relative accuracy. The core only calls
//     them with |x| <= pi.
//   * atan2 follows C's signs for zeros and infinities; atan2(0, 0) = 0.
#pragma once

#include "sora/detail/require_cxx17.hpp"  // first: a clear error below C++17

#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "sora/detail/compiler.hpp"

namespace sora {

template <typename T>
inline constexpr bool is_float_scalar_v = std::is_same_v<T, float> || std::is_same_v<T, double>;

template <typename T>
struct Constants {
  static_assert(is_float_scalar_v<T>, "sora scalars are float or double");
  static constexpr T pi = static_cast<T>(0x1.921fb54442d18p+1);
  static constexpr T half_pi = static_cast<T>(0x1.921fb54442d18p+0);
  static constexpr T quarter_pi = static_cast<T>(0x1.921fb54442d18p-1);
  static constexpr T two_over_pi = static_cast<T>(0x1.45f306dc9c883p-1);
  static constexpr T eps = std::numeric_limits<T>::epsilon();
};

namespace detail {

// a == b where exact floating-point equality is meant (a zero test, a
// bit-for-bit comparison): the one place -Wfloat-equal is silenced, so the
// headers stay clean under it and the comparison compiles as it is written.
SORA_DETAIL_FLOAT_EQUAL_BEGIN
template <typename T>
constexpr bool exactly_equal(T a, T b) {
  return a == b;
}
SORA_DETAIL_FLOAT_EQUAL_END

}  // namespace detail

/// True for every value except NaN and +-infinity. No `<cmath>` needed:
/// x - x is 0 for finite x and NaN otherwise.
template <typename T>
constexpr bool is_finite(T x) {
  return detail::exactly_equal(x - x, T(0));
}

template <typename T>
constexpr T abs(T x) {
  return x < T(0) ? -x : x;
}

template <typename T>
constexpr T square(T x) {
  return x * x;
}

namespace detail {

// IEEE-754 layout facts for the two supported types.
template <typename T>
struct FloatBits;
template <>
struct FloatBits<float> {
  using U = std::uint32_t;
  static constexpr int mantissa_bits = 23;
  static constexpr int bias = 127;
  static constexpr U exp_mask = 0xFFu;
};
template <>
struct FloatBits<double> {
  using U = std::uint64_t;
  static constexpr int mantissa_bits = 52;
  static constexpr int bias = 1023;
  static constexpr U exp_mask = 0x7FFu;
};

// 2^e as T, for |e| within the normal range, built from bits (constexpr).
template <typename T>
constexpr T pow2(int e) {
  using B = FloatBits<T>;
  const auto biased =
      static_cast<typename B::U>(e + B::bias);  // NOLINT(bugprone-misplaced-widening-cast): |e|
                                                // within the normal range, so e + bias fits int
  return __builtin_bit_cast(T, static_cast<typename B::U>(biased << B::mantissa_bits));
}

// Power-of-two rescaling for squared norms (the idea of LAPACK's dnrm2 and
// Blue, ACM TOMS 4(1), 1978, with one exact multiplication instead of three
// accumulators). A vector whose squared norm, as rounded, lies in
// [safe_lo, safe_hi] is used as it is: no square under- or overflows enough
// to matter (a subnormal square is off by at most 2^-1075 / 2^-150, nothing
// against safe_lo), and 1/sqrt of it is finite. Outside that range (0 or
// subnormal from tiny components, Inf from huge ones) the components are
// multiplied by `up` or `down`: exact, and chosen so that the scaled squared
// norm is again inside the normal range for every finite input:
//   up:   the smallest non-zero component (2^-1074 / 2^-149) scaled has a
//         normal square (2^-948 / 2^-98), and every component below
//         sqrt(safe_lo) scaled has 4 squares below the largest T
//         (2^(2 (-100 + 600) + 2) / 2^(2 (-38 + 100) + 2)).
//   down: the largest component (< 2^1024 / 2^128) scaled has 4 squares
//         below the largest T, and with n2 > safe_hi the largest component
//         (>= sqrt(safe_hi)/2) scaled still has a normal square.
template <typename T>
struct NormRange;
template <>
struct NormRange<float> {
  static constexpr float safe_lo = 0x1p-76f;
  static constexpr float safe_hi = 0x1p76f;
  static constexpr float up = 0x1p100f;
  static constexpr float down = 0x1p-80f;
};
template <>
struct NormRange<double> {
  static constexpr double safe_lo = 0x1p-200;
  static constexpr double safe_hi = 0x1p200;
  static constexpr double up = 0x1p600;
  static constexpr double down = 0x1p-600;
};

/// A vector (or quaternion) multiplied by an exact power of two `scale`, and
/// its squared norm n2 after that.
template <typename V, typename T>
struct NormRescaled {
  V v;
  T n2;
  T scale;  ///< v = input * scale; 1 when the input was used as it is
};

/// v as it is when its squared norm is safe (see NormRange), else v scaled
/// by up or down. For finite v: n2 is 0 only for the zero vector and never
/// Inf. A non-finite v gives a NaN or Inf n2. V is Vec3<T> or Quat<T>.
template <typename T, typename V>
constexpr NormRescaled<V, T> rescale_for_norm(const V& v) {
  using R = NormRange<T>;
  const T n2 = squared_norm(v);
  if (n2 >= R::safe_lo && n2 <= R::safe_hi) return {v, n2, T(1)};
  const T f = n2 < R::safe_lo ? R::up : R::down;  // NaN: down, stays NaN
  const V u = f * v;
  return {u, squared_norm(u), f};
}

}  // namespace detail

/// Square root, within 1 ulp. Splits x = m * 4^k with m in [0.5, 2), takes a
/// linear first guess for sqrt(m) and refines it with Newton's iteration
/// y <- (y + m/y)/2, whose error squares each step.
template <typename T>
constexpr T sqrt(T x) {
  using B = detail::FloatBits<T>;
  if (!(x > T(0))) {
    if (detail::exactly_equal(x, T(0))) return x;  // keeps the sign of zero
    return std::numeric_limits<T>::quiet_NaN();    // x < 0 or NaN
  }
  if (!is_finite(x)) return x;  // +inf
  // Lift subnormals into the normal range first (2^(2*32) scales sqrt by 2^32).
  int post_shift = 0;
  if (x < std::numeric_limits<T>::min()) {
    x *= detail::pow2<T>(64);
    post_shift = -32;
  }
  const auto bits = __builtin_bit_cast(typename B::U, x);
  const int e = static_cast<int>((bits >> B::mantissa_bits) & B::exp_mask) - B::bias;
  // m = x / 2^(2k), in [0.5, 2): choose k = floor((e + 1) / 2).
  const int k = (e >= 0) ? (e + 1) / 2 : -((-e) / 2);
  const T m = (x * detail::pow2<T>(-k)) * detail::pow2<T>(-k);  // 2^(-2k) may not exist
  T y = T(0.4173) + T(0.5907) * m;  // linear fit of sqrt on [0.5, 2): 9% worst error
  constexpr int iterations = std::is_same_v<T, float> ? 4 : 5;
  for (int i = 0; i < iterations; ++i) y = T(0.5) * (y + m / y);
  return y * detail::pow2<T>(k + post_shift);
}

namespace detail {

// Reciprocals 1/(n(n-1)) for n = 2..max, so the polynomials below multiply
// (an FPU divide costs 14+ cycles; soft-float divides far more).
template <typename T, int Max>
struct FactorStepTable {
  T inv[static_cast<std::size_t>(Max) + 1] = {};
  constexpr FactorStepTable() {
    for (int n = 2; n <= Max; ++n) inv[n] = T(1) / static_cast<T>(n * (n - 1));
  }
};

// Taylor polynomials of sin and cos on |r| <= pi/4 in Horner form in r^2.
// Truncation after r^15 (double) / r^9 (float): the first omitted term is
// (pi/4)^17/17! = 4.6e-17 and (pi/4)^11/11! = 1.8e-9, below half an ulp of
// the result, which is >= sin(pi/4) relative to the largest terms.
//   sin r = r (1 - r^2/(2*3) (1 - r^2/(4*5) (1 - ...)))
//   cos r =    1 - r^2/(1*2) (1 - r^2/(3*4) (1 - ...))
template <typename T>
constexpr T sin_poly(T r) {
  constexpr int last = std::is_same_v<T, float> ? 9 : 15;  // highest odd power
  constexpr FactorStepTable<T, last> table{};
  const T r2 = r * r;
  T acc = T(1);
  for (int n = last; n >= 3; n -= 2) acc = T(1) - r2 * table.inv[n] * acc;
  return r * acc;
}

template <typename T>
constexpr T cos_poly(T r) {
  constexpr int last = std::is_same_v<T, float> ? 10 : 16;  // highest even power
  constexpr FactorStepTable<T, last> table{};
  const T r2 = r * r;
  T acc = T(1);
  for (int n = last; n >= 2; n -= 2) acc = T(1) - r2 * table.inv[n] * acc;
  return acc;
}

// Cody–Waite split of pi/2 into parts whose products with a small integer k
// are exact (each part has only 12 (float) or 33 (double) significant bits),
// so x - k*pi/2 loses nothing to cancellation.
template <typename T>
struct HalfPiSplit;
template <>
struct HalfPiSplit<float> {
  static constexpr float p1 = 0x1.92p+0f;
  static constexpr float p2 = 0x1.fb4p-12f;
  static constexpr float p3 = 0x1.4442d0p-24f;
  static constexpr float max_quadrant = 2048.0f;
};
template <>
struct HalfPiSplit<double> {
  static constexpr double p1 = 0x1.921fb544p+0;
  static constexpr double p2 = 0x1.0b4611a6p-34;
  static constexpr double p3 = 0x1.3198a2e037073p-69;
  static constexpr double max_quadrant = 524288.0;
};

}  // namespace detail

/// Result of sincos: both values from one argument reduction.
template <typename T>
struct SinCos {
  T sin;
  T cos;
};

/// sin(x) and cos(x) together (see the file comment for the accurate range).
template <typename T>
constexpr SinCos<T> sincos(T x) {
  if (!is_finite(x)) {
    const T nan = std::numeric_limits<T>::quiet_NaN();
    return {nan, nan};
  }
  using S = detail::HalfPiSplit<T>;
  // Outside the accurate range, fold x into it by whole turns. n * 2pi is
  // rounded, so the folded angle is not the true residue (documented above),
  // but each pass shrinks |x| by about eps and the result stays bounded.
  constexpr T two_pi = T(2) * Constants<T>::pi;
  constexpr T fold_above = S::max_quadrant * Constants<T>::half_pi;
  for (int pass = 0; pass < 64 && abs(x) > fold_above; ++pass) {
    T turns = x / two_pi;
    // Round to a whole number of turns: values of 2^(digits-1) and above are
    // whole already; below, adding and removing 1.5 * 2^(digits-1) rounds.
    constexpr T whole_above = detail::pow2<T>(std::numeric_limits<T>::digits - 1);
    if (abs(turns) < whole_above) {
      constexpr T magic = T(1.5) * whole_above;
      turns = turns < T(0) ? -((-turns + magic) - magic) : (turns + magic) - magic;
    }
    x -= turns * two_pi;
  }
  // Quadrant k = nearest integer to x / (pi/2); |kf| <= max_quadrant + 1.
  const T kf = x * Constants<T>::two_over_pi;
  const auto k = static_cast<std::int32_t>(kf < T(0) ? kf - T(0.5) : kf + T(0.5));
  const T kt = static_cast<T>(k);
  const T r = ((x - kt * S::p1) - kt * S::p2) - kt * S::p3;
  const T s = detail::sin_poly(r);
  const T c = detail::cos_poly(r);
  // Rotate (s, c) by k quarter turns. k & 3 is well defined for negative k in
  // two's complement (C++20 guarantees it; every supported compiler does it).
  switch (static_cast<std::uint32_t>(k) & 3u) {
    case 0:
      return {s, c};
    case 1:
      return {c, -s};
    case 2:
      return {-s, -c};
    default:
      return {-c, s};
  }
}

template <typename T>
constexpr T sin(T x) {
  return sincos(x).sin;
}

template <typename T>
constexpr T cos(T x) {
  return sincos(x).cos;
}

namespace detail {

// 1/(2n+1) for n = 0..N-1: the coefficients of the atan series.
template <typename T, int N>
struct OddReciprocals {
  T v[static_cast<std::size_t>(N)] = {};
  constexpr OddReciprocals() {
    for (int n = 0; n < N; ++n) v[n] = T(1) / static_cast<T>(2 * n + 1);
  }
};

// atan(t) for 0 <= t <= 1. Above tan(pi/12) the identity
// atan(t) = pi/6 + atan((sqrt3*t - 1)/(sqrt3 + t)) brings the argument into
// |u| <= tan(pi/12) = 0.268, where the alternating series converges fast:
// the first omitted term is 0.268^(2n+1)/(2n+1) < eps/2 for n = 13 (double)
// and n = 6 (float).
template <typename T>
constexpr T atan_unit(T t) {
  constexpr T tan_pi_12 = static_cast<T>(0x1.126145e9ecd56p-2);
  constexpr T sqrt3 = static_cast<T>(0x1.bb67ae8584caap+0);
  constexpr T pi_6 = static_cast<T>(0x1.0c152382d7366p-1);
  T offset = T(0);
  if (t > tan_pi_12) {
    t = (sqrt3 * t - T(1)) / (sqrt3 + t);
    offset = pi_6;
  }
  constexpr int terms = std::is_same_v<T, float> ? 7 : 14;
  constexpr OddReciprocals<T, terms> inv{};
  const T t2 = t * t;
  T acc = T(0);
  for (int n = terms - 1; n >= 0; --n) acc = inv.v[n] - t2 * acc;
  return offset + t * acc;
}

}  // namespace detail

/// atan2(y, x) in [-pi, pi], with C's conventions for signed zeros and
/// infinities (atan2(+-0, +0) = +-0, atan2(+-0, -0) = +-pi).
template <typename T>
constexpr T atan2(T y, T x) {
  using C = Constants<T>;
  if (!detail::exactly_equal(y, y) || !detail::exactly_equal(x, x))
    return std::numeric_limits<T>::quiet_NaN();
  const bool y_neg = y < T(0) || (detail::exactly_equal(y, T(0)) && T(1) / y < T(0));
  const bool x_neg = x < T(0) || (detail::exactly_equal(x, T(0)) && T(1) / x < T(0));
  const T ay = abs(y);
  const T ax = abs(x);
  T angle = T(0);  // angle of (ax, ay) in [0, pi/2]
  if (detail::exactly_equal(ay, T(0))) {
    angle = T(0);
  } else if (detail::exactly_equal(ax, T(0))) {
    angle = C::half_pi;
  } else if (!is_finite(ay) || !is_finite(ax)) {
    if (!is_finite(ay) && !is_finite(ax))
      angle = C::quarter_pi;
    else
      angle = is_finite(ax) ? C::half_pi : T(0);
  } else if (ay <= ax) {
    angle = detail::atan_unit(ay / ax);
  } else {
    angle = C::half_pi - detail::atan_unit(ax / ay);
  }
  if (x_neg) angle = C::pi - angle;
  return y_neg ? -angle : angle;
}

}  // namespace sora
