// SPDX-License-Identifier: MIT
// sora — the interval rules of the higher-order SORA step (docs/coning.md).
//
// A gyro delivers rate samples w_0 .. w_{n-1} (oldest first) at uniform
// spacing h. The interval integrated is the one between the two newest,
// [t_{n-2}, t_{n-1}]; the older samples only shape the interpolating
// polynomial w(t) of degree n-1 through all n (no look-ahead). Over the
// interval the rotation vector is, to second order (Bortz 1971, eq. for
// phi' truncated after the commutation term; Savage 1998, sec. 7):
//   phi = theta(h) + 1/2 int_0^h theta(t) x w(t) dt,   theta(t) = int_0^t w
// and with w the interpolant both integrals are exact in the samples:
//   theta(h)      = h   sum_i      b_i  w_i          (b: Adams-Moulton weights)
//   1/2 int(...)  = h^2 sum_{i<j}  c_ij w_i x w_j    (older crosses newer)
// n = 1 is not interpolation: it is SORA's own rule, the older endpoint held
// over the interval (phi = h w_0), with no cross term.
//
// The coefficients below are exact rationals, derived in docs/coning.md and
// re-derived numerically by tests/coning_test.cpp (fine quadrature of the
// Lagrange basis). They are written in the difference form used by
// coning_rotation_vector(): with d_i = w_i - w_{n-1} (d_{n-1} = 0),
//   sum_i b_i w_i             = w_{n-1} + sum_{i<n-1} b_i d_i   (sum b_i = 1)
//   sum_{i<j} c_ij w_i x w_j  = w_{n-1} x (sum_i g_i d_i) + sum_{i<j<n-1} c_ij d_i x d_j
// with g_m = sum_{i<m} c_im - sum_{j>m} c_mj. For a constant rate every d_i
// is exactly zero, so phi = h w_{n-1} bit for bit: the single-sample step.
#pragma once

#include "sora/detail/require_cxx17.hpp"  // first: a clear error below C++17

#include <cstdint>

#include "sora/vec3.hpp"

namespace sora {

/// A rational coefficient num/den.
struct ConingRational {
  std::int64_t num;
  std::int64_t den;
  template <typename T>
  constexpr T as() const {
    return static_cast<T>(num) / static_cast<T>(den);
  }
};

/// The rule for n points (1..4): weights b_i and cross coefficients c_ij
/// (i < j, indices oldest first), exact.
struct ConingRule {
  int points;
  ConingRational b[4];
  ConingRational c[4][4];  ///< c[i][j] for i < j; the rest is 0/1
};

namespace detail {
inline constexpr ConingRational r0{0, 1};
}  // namespace detail

/// The rules, indexed by point count - 1. Provenance: docs/coning.md, sec. 2.
inline constexpr ConingRule coning_rules[4] = {
    // n = 1: SORA's zero-order hold of the older sample (w_0 held).
    {1, {{1, 1}, detail::r0, detail::r0, detail::r0}, {}},
    // n = 2: linear; trapezoid plus the classic (h^2/12) w_0 x w_1.
    {2, {{1, 2}, {1, 2}, detail::r0, detail::r0}, {{detail::r0, {1, 12}, detail::r0, detail::r0}}},
    // n = 3: quadratic through t = -h, 0, h.
    {3,
     {{-1, 12}, {2, 3}, {5, 12}, detail::r0},
     {{detail::r0, {1, 120}, {-1, 120}, detail::r0},
      {detail::r0, detail::r0, {11, 120}, detail::r0}}},
    // n = 4: cubic through t = -2h, -h, 0, h (Adams-Moulton 4).
    {4,
     {{1, 24}, {-5, 24}, {19, 24}, {3, 8}},
     {{detail::r0, {1, 6720}, {-13, 2520}, {73, 20160}},
      {detail::r0, detail::r0, {157, 6720}, {-2, 105}},
      {detail::r0, detail::r0, detail::r0, {1963, 20160}}}},
};

/// g_m of the difference form above, for the n-point rule (m < n - 1).
constexpr ConingRational coning_g(const ConingRule& rule, int m) {
  // Common denominator 20160 covers every c_ij above.
  constexpr std::int64_t den = 20160;
  std::int64_t num = 0;
  for (int i = 0; i < m; ++i) num += rule.c[i][m].num * (den / rule.c[i][m].den);
  for (int j = m + 1; j < rule.points; ++j) num -= rule.c[m][j].num * (den / rule.c[m][j].den);
  return {num, den};
}

/// The pair terms of the 4-point rule are one cross product (docs/coning.md,
/// sec. 2): c_12 = ratio * c_01 exactly, so
///   sum_{i<j<3} c_ij d_i x d_j = (d_0 - ratio d_2) x (c_01 d_1 + c_02 d_2).
inline constexpr std::int64_t coning4_pair_ratio =
    (coning_rules[3].c[1][2].num * coning_rules[3].c[0][1].den) /
    (coning_rules[3].c[1][2].den * coning_rules[3].c[0][1].num);
static_assert(coning_rules[3].c[1][2].num * coning_rules[3].c[0][1].den ==
                  coning4_pair_ratio * coning_rules[3].c[0][1].num * coning_rules[3].c[1][2].den,
              "c_12 is an integer multiple of c_01 in the 4-point rule (157)");

/// Coefficients of one rule in the scalar type T, difference form.
template <typename T>
struct ConingWeights {
  int points = 1;
  T b[3] = {};   ///< b_i for the d_i, i < n - 1
  T g[3] = {};   ///< g_i
  T c01 = T(0);  ///< c_01 (n = 4: d_0 x d_1; n = 3: d_0 x d_1)
  T c02 = T(0);  ///< c_02 (n = 4 only)
  T c12 = T(0);  ///< c_12 (n = 4 only)
  constexpr explicit ConingWeights(int n) : points(n) {
    const ConingRule& r = coning_rules[n - 1];
    for (int i = 0; i + 1 < n; ++i) {
      b[i] = r.b[i].template as<T>();
      g[i] = coning_g(r, i).template as<T>();
    }
    if (n >= 3) c01 = r.c[0][1].template as<T>();
    if (n == 4) {
      c02 = r.c[0][2].template as<T>();
      c12 = r.c[1][2].template as<T>();
    }
  }
};

/// The interval's rotation vector from the N newest samples v[0..N-1]
/// (oldest first, uniform spacing), each in "per scale" units: phi =
/// scale * (linear part) + scale^2 * (cross part). scale is h for rates in
/// rad/s, or k (rad per count per sample) for raw counts. N = 1 returns
/// scale * v[0]. Cost for N = 4: 48 multiplies, 2 cross products included
/// (docs/coning.md, sec. 2). N is a template parameter so that the loops
/// unroll and the weights fold into the code (the integrators' per-sample
/// path); coning_rotation_vector(v, n, scale) dispatches on a run-time n.
template <int N, typename T>
constexpr Vec3<T> coning_rotation_vector_n(const Vec3<T>* v, T scale) {
  static_assert(N >= 1 && N <= 4, "the rules have 1 to 4 points");
  if constexpr (N == 1) {
    return scale * v[0];
  } else {
    const Vec3<T>& newest = v[N - 1];
    constexpr ConingWeights<T> w{N};
    // d_i formed where used (the compiler shares the subtractions): a local
    // array of them would be zero-filled first, a memset call on the FPU
    // cores that cost a quarter of the order-4 step.
    auto d = [&](int i) { return v[i] - newest; };
    Vec3<T> lin = w.b[0] * d(0);
    Vec3<T> gsum = w.g[0] * d(0);
    for (int i = 1; i + 1 < N; ++i) {
      lin = lin + w.b[i] * d(i);
      gsum = gsum + w.g[i] * d(i);
    }
    Vec3<T> crs = cross(newest, gsum);
    if constexpr (N == 3) crs = crs + w.c01 * cross(d(0), d(1));
    if constexpr (N == 4) {
      // The pair terms as one cross product (coning4_pair_ratio above; the
      // fixed step uses the same).
      crs = crs + cross(d(0) - T(coning4_pair_ratio) * d(2), w.c01 * d(1) + w.c02 * d(2));
    }
    // scale * newest first and alone, so a constant rate (d = 0, every other
    // term exactly 0) gives exactly the single-sample phi = scale * newest.
    return scale * newest + scale * (lin + scale * crs);
  }
}

/// As coning_rotation_vector_n, for n = 1..4 known only at run time (n
/// outside 1..4 is treated as 1, or 4 above).
template <typename T>
constexpr Vec3<T> coning_rotation_vector(const Vec3<T>* v, int n, T scale) {
  switch (n) {
    case 2:
      return coning_rotation_vector_n<2>(v, scale);
    case 3:
      return coning_rotation_vector_n<3>(v, scale);
    case 4:
      return coning_rotation_vector_n<4>(v, scale);
    default:
      return n > 4 ? coning_rotation_vector_n<4>(v, scale) : coning_rotation_vector_n<1>(v, scale);
  }
}

}  // namespace sora
