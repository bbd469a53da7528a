// SPDX-License-Identifier: MIT
// sora — the two even functions of the rotation angle that the exp map needs.
//
// For a rotation vector phi with angle theta = |phi|, the unit quaternion is
//   exp(phi/2) = ( cos(theta/2),  (sin(theta/2)/theta) * phi ).
// Both factors are even in theta, so they are power series in theta^2:
//   cos(theta/2)         = sum_n (-1)^n (theta^2/4)^n / (2n)!
//   sin(theta/2)/theta   = 1/2 sum_n (-1)^n (theta^2/4)^n / (2n+1)!
// which is how the per-sample update avoids sqrt, division and trig calls,
// and why no angle is ever divided by when it is near zero.
#pragma once

#include "sora/detail/require_cxx17.hpp"  // first: a clear error below C++17

#include <cstddef>
#include <type_traits>

#include "sora/scalar.hpp"

namespace sora {

template <typename T>
struct HalfAngle {
  T cos_half;             ///< cos(theta/2)
  T sin_half_over_theta;  ///< sin(theta/2)/theta, -> 1/2 as theta -> 0
  /// 1 - cos(theta/2) to full relative precision (not cos_half's rounding
  /// of it): the integrator adds q * (this) instead of multiplying q by a
  /// cos_half that is 1 - a few ulps, whose rounding would not average out.
  T one_minus_cos_half;
};

namespace detail {

// Number of series terms per scalar type: enough that the series covers the
// per-sample angles of real gyros (2000 deg/s at 1 kHz is 0.035 rad) while
// staying short on an FPU.
template <typename T>
inline constexpr int half_angle_terms = std::is_same_v<T, float> ? 4 : 6;

// Largest theta^2 for which the first omitted cosine term,
// (theta^2/4)^N / (2N)!, is at most eps/4 (a quarter ulp of cos near 1; the
// sine series' omitted term is smaller by 1/(2N+1)). Found by bisection at
// compile time, so the threshold follows the scalar type.
template <typename T, int n_terms = half_angle_terms<T>>
constexpr T series_theta_sq_limit() {
  double factorial = 1.0;
  for (int k = 2; k <= 2 * n_terms; ++k) factorial *= k;
  const double target = static_cast<double>(Constants<T>::eps) / 4.0 * factorial;
  double lo = 0.0;
  double hi = 16.0;  // theta^2/4 = 4: far above any useful limit
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    double power = 1.0;
    for (int k = 0; k < n_terms; ++k) power *= mid;
    if (power <= target)
      lo = mid;
    else
      hi = mid;
  }
  return static_cast<T>(4.0 * lo);
}

template <typename T, int n_terms = half_angle_terms<T>>
struct HalfAngleSeries {
  static_assert(n_terms >= 2, "the series needs the theta^2 term");
  T cos_coeff[static_cast<std::size_t>(n_terms)] = {};
  T sinc_coeff[static_cast<std::size_t>(n_terms)] = {};
  constexpr HalfAngleSeries() {
    // Coefficients of (theta^2)^n: (-1)^n / (4^n (2n)!) and (-1)^n / (2 * 4^n (2n+1)!).
    double c = 1.0;
    double s = 0.5;
    for (int n = 0; n < n_terms; ++n) {
      cos_coeff[n] = static_cast<T>(c);
      sinc_coeff[n] = static_cast<T>(s);
      c *= -1.0 / (4.0 * (2 * n + 1) * (2 * n + 2));
      s *= -1.0 / (4.0 * (2 * n + 2) * (2 * n + 3));
    }
  }
};

}  // namespace detail

/// theta^2 below which half_angle() uses the series (derived from the scalar
/// type: about 0.74 rad^2 for float, 0.22 rad^2 for double).
template <typename T>
inline constexpr T half_angle_series_limit_sq = detail::series_theta_sq_limit<T>();

/// The series with NTerms terms (powers theta^0 .. theta^(2 NTerms - 2)),
/// valid for 0 <= theta_sq <= detail::series_theta_sq_limit<T, NTerms>().
/// half_angle_series() below is this with the default number of terms; the
/// integrator's per-sample step uses a shorter one (sora/integrator.hpp).
template <typename T, int NTerms>
constexpr HalfAngle<T> half_angle_series_n(T theta_sq) {
  constexpr detail::HalfAngleSeries<T, NTerms> k{};
  constexpr int last = NTerms - 1;
  // 1 - cos(theta/2) = -sum_{n>=1} cos_coeff[n] theta^(2n): Horner without
  // the constant term, so tiny angles keep every significant bit.
  T a = -k.cos_coeff[last];
  T s = k.sinc_coeff[last];
  for (int n = last - 1; n >= 1; --n) {
    a = -k.cos_coeff[n] + theta_sq * a;
    s = k.sinc_coeff[n] + theta_sq * s;
  }
  a = theta_sq * a;
  s = k.sinc_coeff[0] + theta_sq * s;
  return {T(1) - a, s, a};
}

/// Series branch only: valid for 0 <= theta_sq <= half_angle_series_limit_sq.
/// No sqrt, no division, no trig: 2 * half_angle_terms multiply-adds.
template <typename T>
constexpr HalfAngle<T> half_angle_series(T theta_sq) {
  return half_angle_series_n<T, detail::half_angle_terms<T>>(theta_sq);
}

/// cos(theta/2) and sin(theta/2)/theta for theta_sq = theta^2 >= 0 (finite).
/// Series below the limit, sqrt + sincos above it. Negative or NaN theta_sq
/// is outside the contract and returns the identity factors {1, 1/2, 0}.
template <typename T>
constexpr HalfAngle<T> half_angle(T theta_sq) {
  if (theta_sq <= half_angle_series_limit_sq<T>) {
    if (!(theta_sq >= T(0))) return {T(1), T(0.5), T(0)};
    return half_angle_series(theta_sq);
  }
  if (!is_finite(theta_sq)) return {T(1), T(0.5), T(0)};
  const T theta = sora::sqrt(theta_sq);
  const SinCos<T> sc = sora::sincos(T(0.5) * theta);
  // 1 - cos = sin^2 / (1 + cos) keeps relative precision while cos > 0; for
  // cos <= 0 the difference 1 - cos >= 1 has no cancellation.
  const T one_minus_cos = sc.cos > T(0) ? sc.sin * sc.sin / (T(1) + sc.cos) : T(1) - sc.cos;
  return {sc.cos, sc.sin / theta, one_minus_cos};
}

}  // namespace sora
