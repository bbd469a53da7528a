// SPDX-License-Identifier: MIT
// sora — a positive scale factor with 31 significant bits at any magnitude.
//
// The fixed-point integrator's constants span many decades: a gyro's
// k = (rad/s per LSB) * dt is ~1e-6 rad per LSB, a dt is ~1e-3 s. In a plain
// Q1.31 word such a k keeps only ~11 significant bits (2,300 LSB), a 2e-4
// scale error that grows to over a radian in 1000 turns. FixedScale is a
// mantissa and a binary exponent instead: value = mantissa * 2^-shift with
// mantissa in [2^30, 2^31), so every scale is held to 2^-31 relative.
#pragma once

#include "sora/detail/require_cxx17.hpp"  // first: a clear error below C++17

#include <cstdint>
#include <type_traits>

#include "sora/fixed/q.hpp"
#include "sora/scalar.hpp"

namespace sora {

struct FixedScale {
  /// In [2^30, 2^31) for a valid scale; 0 marks an invalid one.
  std::uint32_t mantissa = 0;
  /// value = mantissa * 2^-shift, shift in [min_shift, max_shift].
  std::int32_t shift = 0;

  /// Range of shift: values from 2^-162 to 2^62, far beyond any gyro scale,
  /// and small enough that the integrator's exponent arithmetic stays in int.
  static constexpr std::int32_t min_shift = -31;
  static constexpr std::int32_t max_shift = 192;

  constexpr bool valid() const {
    return mantissa >= (std::uint32_t{1} << 30) && mantissa < (std::uint32_t{1} << 31) &&
           shift >= min_shift && shift <= max_shift;
  }

  /// The FixedScale nearest to x (mantissa rounded to nearest, ties up).
  /// Returns an invalid scale (valid() == false) for x NaN, Inf, <= 0, or
  /// outside [2^-162, 2^62). Meant for configuration time (constexpr, or
  /// once at start-up: on a core without an FPU the double arithmetic is a
  /// soft-float library call, never on the per-sample path).
  static constexpr FixedScale from_double(double x) {
    if (!(x > 0.0) || !is_finite(x)) return {};
    constexpr double lo = 1073741824.0;  // 2^30
    constexpr double hi = 2147483648.0;  // 2^31
    std::int32_t s = 0;
    while (x >= hi) {  // scaling by powers of two is exact
      x *= 0.5;
      if (--s < min_shift) return {};
    }
    while (x < lo) {
      x *= 2.0;
      if (++s > max_shift) return {};
    }
    // x in [2^30, 2^31): x + 0.5 is exact (ulp(x) <= 2^-22), so this rounds.
    auto m = static_cast<std::uint64_t>(x + 0.5);
    if (m == (std::uint64_t{1} << 31)) {
      m >>= 1;
      if (--s < min_shift) return {};
    }
    return {static_cast<std::uint32_t>(m), s};
  }

  /// The scale of a positive Q value, exactly (its raw value normalised, no
  /// rounding). Invalid for x <= 0.
  template <typename S, int F>
  static constexpr FixedScale from_q(Q<S, F> x) {
    if (x.raw() <= 0) return {};
    auto m = static_cast<std::uint32_t>(x.raw());
    std::int32_t s = F;
    while (m < (std::uint32_t{1} << 30)) {
      m <<= 1;  // unsigned: defined
      ++s;
    }
    return {m, s};
  }

  /// mantissa * 2^-shift as a double (exact), 0 for an invalid scale.
  constexpr double to_double() const {
    if (!valid()) return 0.0;
    double v = static_cast<double>(mantissa);
    for (std::int32_t i = 0; i < shift; ++i) v *= 0.5;
    for (std::int32_t i = 0; i > shift; --i) v *= 2.0;
    return v;
  }
};

}  // namespace sora
