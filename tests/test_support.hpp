// SPDX-License-Identifier: MIT
// Shared helpers for the core tests: hard-case inputs, seeded random
// rotations, and tolerance conventions. Host-only (uses <random>, <cmath>).
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "sora/sora.hpp"

namespace sora::test {

/// Machine epsilon of T, as the unit of every tolerance below.
template <typename T>
constexpr double eps_of() {
  return static_cast<double>(std::numeric_limits<T>::epsilon());
}

/// A fixed-seed generator: every test run sees the same "random" cases.
inline std::mt19937_64& rng() {
  static std::mt19937_64 engine(0x50'52'41'2011ULL);  // "SORA" 2011
  return engine;
}

inline double uniform(double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng());
}

/// Uniformly distributed unit quaternion (Shoemake's subgroup algorithm).
inline Quat<double> random_unit_quat() {
  const double u1 = uniform(0.0, 1.0), u2 = uniform(0.0, 2.0 * M_PI), u3 = uniform(0.0, 2.0 * M_PI);
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  return {a * std::sin(u2), a * std::cos(u2), b * std::sin(u3), b * std::cos(u3)};
}

inline Vec3<double> random_unit_vec() {
  for (;;) {
    const Vec3<double> v{uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)};
    const double n = std::sqrt(dot(v, v));
    if (n > 0.1 && n <= 1.0) return (1.0 / n) * v;
  }
}

/// Rotation vectors that exercise every branch: zero, tiny, the series/general
/// threshold, moderate, just below pi, exactly pi, and beyond pi.
inline std::vector<Vec3<double>> hard_rotation_vectors() {
  std::vector<Vec3<double>> out;
  const double series_edge = std::sqrt(static_cast<double>(half_angle_series_limit_sq<double>));
  // clang-format off
  const double angles[] = {0.0,       1e-300,          1e-12,          1e-9,
                           1e-5,      1e-3,            series_edge * (1 - 1e-12),
                           series_edge * (1 + 1e-12),  0.5,            1.0,
                           2.0,       M_PI - 1e-6,     M_PI - 1e-12,   M_PI};
  // clang-format on
  const Vec3<double> axes[] = {{1, 0, 0},  {0, 1, 0},          {0, 0, 1},
                               {-1, 0, 0}, {0.48, -0.6, 0.64}, {0.75, 0.9, 0.6}};
  for (const auto& axis_raw : axes) {
    const Vec3<double> axis = (1.0 / std::sqrt(dot(axis_raw, axis_raw))) * axis_raw;
    for (double a : angles) out.push_back(a * axis);
  }
  return out;
}

/// Rotation angle (rad) between two attitudes, in double, computed with libm
/// (independent of the core's own atan2/sqrt).
inline double reference_angle_between(const Quat<double>& a, const Quat<double>& b) {
  const double na = std::sqrt(dot(a, a)), nb = std::sqrt(dot(b, b));
  const Quat<double> d = conjugate(a) * b;
  const double v = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z) / (na * nb);
  const double w = std::fabs(d.w) / (na * nb);
  return 2.0 * std::atan2(v, w);
}

/// Reference exp map with libm.
inline Quat<double> reference_exp(const Vec3<double>& phi) {
  const double theta = std::sqrt(dot(phi, phi));
  if (theta == 0.0) return Quat<double>::identity();
  const double s = std::sin(theta / 2) / theta;
  return {std::cos(theta / 2), s * phi.x, s * phi.y, s * phi.z};
}

}  // namespace sora::test
