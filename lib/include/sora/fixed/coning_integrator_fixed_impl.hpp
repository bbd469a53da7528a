// SPDX-License-Identifier: MIT
// sora — implementation details of ConingIntegratorFixed
// (sora/fixed/coning_integrator_fixed.hpp): the coning rules' integer
// numerators and the exact cross products of the commutation term. Not a
// public API; included by that header only.
#pragma once

#include "sora/detail/require_cxx17.hpp"  // first: a clear error below C++17

#include <cstdint>

#include "sora/coning_rule.hpp"
#include "sora/detail/compiler.hpp"
#include "sora/fixed/mul_wide.hpp"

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
  constexpr std::int64_t ratio =
      N == 4 ? coning4_pair_ratio : 0;  // the pair factor d_0 - ratio d_2
  return r.g_abs_sum * d < (std::int64_t{1} << 31) && r.c_abs_sum * d < (std::int64_t{1} << 31) &&
         (1 + ratio) * d < (std::int64_t{1} << 31);
}
static_assert(coning_int_rule_fits<2>() && coning_int_rule_fits<3>() && coning_int_rule_fits<4>(),
              "the coning rules' integer sums must fit 32 bits at the window bound");
static_assert(coning_int_rule<4>.c12 == coning4_pair_ratio * coning_int_rule<4>.c01,
              "the integer pair terms factor as in the float rule");

// a x b for 32-bit a and b, exact: each component is a difference of two
// products below 2^62 in magnitude.
SORA_DETAIL_ALWAYS_INLINE void cross_mul_wide(const std::int32_t (&a)[3],
                                              const std::int32_t (&b)[3], std::int64_t (&out)[3]) {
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
      u[k] = d[0][k] - ratio * d[2][k];          // < 158 * 2^20
      w[k] = r.c01 * d[1][k] + r.c02 * d[2][k];  // < 107 * 2^20
    }
    cross_mul_wide(u, w, b);
  }
}

}  // namespace detail

}  // namespace sora
