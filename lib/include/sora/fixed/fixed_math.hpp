// SPDX-License-Identifier: MIT
// sora — fixed-point square root and atan2 (to a binary angle).
//
// Used by the fixed-point quaternion -> Euler conversion and log map. No
// division, no libm, no floating point at run time (the CORDIC angle table is
// generated at compile time with the core's constexpr double atan).
//
//   isqrt32 / isqrt64                  floor(sqrt(n)), exact
//   isqrt32_rounded / isqrt64_rounded  nearest integer to sqrt(n), exact (no ties exist)
//   sqrt(Q x, Q& root)                 nearest Q to sqrt(x); invalid_argument for x < 0
//   atan2_bam32(y, x)                  angle of (x, y) as a 32-bit binary angle
//                                      (full turn = 2^32), max error 0.82 LSB
#pragma once

#include "sora/detail/require_cxx17.hpp"  // first: a clear error below C++17

#include <cstdint>
#include <limits>
#include <type_traits>

#include "sora/fixed/q.hpp"
#include "sora/scalar.hpp"
#include "sora/status.hpp"

namespace sora {

namespace detail {

template <typename U>
struct IsqrtRem {
  U root;  ///< floor(sqrt(n))
  U rem;   ///< n - root^2, in [0, 2 root]
};

/// Bit-by-bit (restoring) square root: one candidate bit of the root per
/// step, from the top, kept when root^2 stays <= n. Shifts, adds and
/// compares only; 16 steps for 32 bits, 32 for 64. Exact for every n.
template <typename U>
constexpr IsqrtRem<U> isqrt_rem(U n) {
  static_assert(std::is_same_v<U, std::uint32_t> || std::is_same_v<U, std::uint64_t>);
  U bit = U(1) << (std::numeric_limits<U>::digits - 2);  // highest power of 4
  while (bit > n) bit >>= 2;
  U rem = n;
  U root = 0;  // holds root * 2^(step) during the loop; exactly floor(sqrt(n)) at the end
  while (bit != 0) {
    if (rem >= root + bit) {
      rem -= root + bit;
      root = (root >> 1) + bit;
    } else {
      root >>= 1;
    }
    bit >>= 2;
  }
  return {root, rem};
}

}  // namespace detail

/// floor(sqrt(n)), in [0, 65535]. Exact for every n.
constexpr std::uint32_t isqrt32(std::uint32_t n) {
  return detail::isqrt_rem(n).root;
}

/// floor(sqrt(n)), in [0, 2^32 - 1]. Exact for every n.
constexpr std::uint32_t isqrt64(std::uint64_t n) {
  return static_cast<std::uint32_t>(detail::isqrt_rem(n).root);
}

/// sqrt(n) rounded to nearest, in [0, 65536] (isqrt32_rounded(0xFFFFFFFF) =
/// 65536). Ties cannot occur: (r + 1/2)^2 is never an integer, and
/// n >= (r + 1/2)^2  <=>  n - r^2 > r.
constexpr std::uint32_t isqrt32_rounded(std::uint32_t n) {
  const auto r = detail::isqrt_rem(n);
  return r.root + (r.rem > r.root ? 1u : 0u);
}

/// sqrt(n) rounded to nearest, in [0, 2^32] (hence the 64-bit result).
constexpr std::uint64_t isqrt64_rounded(std::uint64_t n) {
  const auto r = detail::isqrt_rem(n);
  return r.root + (r.rem > r.root ? 1u : 0u);
}

/// Square root in the same Q format: root = the Q nearest to sqrt(x)
/// (error <= 1/2 LSB; exact for perfect squares), computed as
/// isqrt_rounded(raw * 2^F). sqrt(max()) never reaches past max(); for
/// Q1_31, sqrt(max()) = max().
/// Returns ok, or invalid_argument for x < 0 (root is then set to 0).
template <typename S, int F>
[[nodiscard]] constexpr Status sqrt(Q<S, F> x, Q<S, F>& root) {
  if (x.raw() < 0) {
    root = Q<S, F>();
    return Status::invalid_argument;
  }
  if constexpr (std::is_same_v<S, std::int16_t>) {
    // raw < 2^15 and F <= 15: raw * 2^F < 2^30.
    const std::uint32_t n = static_cast<std::uint32_t>(x.raw()) << F;
    root = Q<S, F>::from_raw(detail::saturate<S>(static_cast<std::int32_t>(isqrt32_rounded(n))));
  } else {
    // raw < 2^31 and F <= 31: raw * 2^F < 2^62.
    const std::uint64_t n = static_cast<std::uint64_t>(x.raw()) << F;
    root = Q<S, F>::from_raw(detail::saturate<S>(static_cast<std::int64_t>(isqrt64_rounded(n))));
  }
  return Status::ok;
}

namespace detail {

/// CORDIC steps: after step i the angle left over is at most atan(2^-i), so
/// 32 steps leave at most atan(2^-31) = 4.7e-10 rad = 0.32 LSB of a 32-bit
/// binary angle (1 LSB = 2 pi / 2^32 = 1.46e-9 rad).
inline constexpr int kCordicSteps = 32;
/// Unit of the CORDIC angle accumulator: 2^-56 turn. Every table entry is
/// then an integer below 2^53, exact in the double that generates it.
inline constexpr int kCordicAngleBits = 56;

/// atan(2^-i) / (2 pi) in units of 2^-56 turn, i = 0..31 (entry 0 is 1/8
/// turn = 2^53). 256 bytes of .rodata. Generated at compile time with the
/// core's constexpr double atan on [0, 1] (detail::atan_unit in
/// sora/scalar.hpp, ~1 ulp; no libm. sora::atan2 itself cannot be evaluated
/// at compile time in C++17: it declares an uninitialised local);
/// tests/fixed_math_test.cpp regenerates it with <cmath> std::atan.
struct CordicAtanTable {
  std::uint64_t entry[kCordicSteps] = {};

  constexpr CordicAtanTable() {
    double t = 1.0;  // 2^-i, exact
    for (int i = 0; i < kCordicSteps; ++i) {
      const double turns = atan_unit(t) / (2.0 * Constants<double>::pi);
      entry[i] = static_cast<std::uint64_t>(turns * 0x1p56 + 0.5);  // > 0: round to nearest
      t *= 0.5;
    }
  }
};

inline constexpr CordicAtanTable kCordicAtan{};

/// Index of the highest set bit of v > 0 (0..31). Binary search: no CLZ
/// instruction on Cortex-M0, and constexpr without compiler builtins.
constexpr int msb_index(std::uint32_t v) {
  int n = 0;
  if (v >= (std::uint32_t{1} << 16)) {
    v >>= 16;
    n += 16;
  }
  if (v >= (std::uint32_t{1} << 8)) {
    v >>= 8;
    n += 8;
  }
  if (v >= (std::uint32_t{1} << 4)) {
    v >>= 4;
    n += 4;
  }
  if (v >= (std::uint32_t{1} << 2)) {
    v >>= 2;
    n += 2;
  }
  if (v >= (std::uint32_t{1} << 1)) n += 1;
  return n;
}

/// Angle of (big, small) with 0 <= small <= big, big > 0, as a binary angle
/// in [0, 2^29] (0 to 45 degrees), by CORDIC vectoring: rotate the vector
/// towards the x axis by +-atan(2^-i), i = 0..31, summing the rotations.
constexpr std::uint32_t atan_first_octant(std::uint32_t big, std::uint32_t small) {
  // Scale so that big's top bit is bit 60: small inputs keep full precision
  // (the scaling is exact), and the CORDIC gain (1.647) times |v| <= sqrt2 *
  // 2^61 stays below 2^62.3 < 2^63. Only non-negative values are shifted left.
  const int up = 60 - msb_index(big);
  std::int64_t x = static_cast<std::int64_t>(big) << up;
  std::int64_t y = static_cast<std::int64_t>(small) << up;
  std::int64_t z = 0;  // units 2^-56 turn
  for (int i = 0; i < kCordicSteps; ++i) {
    // x stays > 0 (the remaining angle is always below 90 degrees); y changes
    // sign, so its shift goes through shift_right_floor.
    const std::int64_t dx = shift_right_floor(y, i);
    const std::int64_t dy = x >> i;
    const auto step = static_cast<std::int64_t>(kCordicAtan.entry[i]);
    if (y >= 0) {
      x += dx;
      y -= dy;
      z += step;
    } else {
      x -= dx;
      y += dy;
      z -= step;
    }
  }
  // To 2^-32 turn, nearest; z is within 0.32 LSB of an angle in [0, 2^29], so
  // the clamp only guards the contract.
  const std::int64_t a = shift_right_half_away(z, kCordicAngleBits - 32);
  if (a < 0) return 0;
  if (a > (std::int64_t{1} << 29)) return std::uint32_t{1} << 29;
  return static_cast<std::uint32_t>(a);
}

}  // namespace detail

/// The angle of the vector (x, y) from the +x axis, counter-clockwise, as a
/// binary angle: full turn = 2^32, so 2^30 is 90 degrees and the result read
/// as a two's-complement int32 is in [-180, 180) degrees. Same quadrant
/// convention as std::atan2(y, x):
///   (y, x) = (0, +) -> 0, (+, 0) -> 2^30, (0, -) -> 2^31, (-, 0) -> 3 * 2^30;
///   atan2(0, 0) = 0. Every int32 input is valid, INT32_MIN included.
/// Max error 0.82 LSB (1.2e-9 rad) against double std::atan2 (measured in
/// tests/fixed_math_test.cpp); only the scale of (x, y) is irrelevant.
/// Cost: 32 CORDIC steps of 64-bit shift-and-add; no multiply, no division.
constexpr std::uint32_t atan2_bam32(std::int32_t y, std::int32_t x) {
  // |x|, |y| as uint32 (|INT32_MIN| = 2^31 fits; unsigned negation is modular).
  const std::uint32_t ax =
      x < 0 ? 0u - static_cast<std::uint32_t>(x) : static_cast<std::uint32_t>(x);
  const std::uint32_t ay =
      y < 0 ? 0u - static_cast<std::uint32_t>(y) : static_cast<std::uint32_t>(y);
  if ((ax | ay) == 0) return 0;
  // Reduce to the first octant, then undo the reflections (all mod 2^32).
  const bool swapped = ay > ax;
  std::uint32_t a = swapped ? detail::atan_first_octant(ay, ax) : detail::atan_first_octant(ax, ay);
  if (swapped) a = (std::uint32_t{1} << 30) - a;  // reflect about 45 degrees
  if (x < 0) a = (std::uint32_t{1} << 31) - a;    // about 90 degrees
  if (y < 0) a = 0u - a;                          // about 0 degrees
  return a;
}

/// atan2 of two values in the same Q format (the format cancels out).
template <typename S, int F>
constexpr std::uint32_t atan2_bam32(Q<S, F> y, Q<S, F> x) {
  return atan2_bam32(static_cast<std::int32_t>(y.raw()), static_cast<std::int32_t>(x.raw()));
}

}  // namespace sora
