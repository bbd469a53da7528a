// SPDX-License-Identifier: MIT
// sora — every right shift and division of the fixed-point code that drops
// bits, in one place, named by rounding policy and width.
//
// Policies (x = v / 2^s exactly):
//   floor      floor(x). Only where a floor is what the arithmetic needs: the
//              16-bit halves of a product, a residual split, a quotient bit
//              loop. Never as a rounding of a result.
//   half_away  round to nearest, ties away from zero. The Q-format rule
//              (sora/fixed/q.hpp: x*y and (-x)*y are exact negatives), and
//              every rounding off the per-sample path (conversions, the table
//              step, renormalisation, magnitudes).
//   half_up    floor(x + 1/2): round to nearest, ties towards +inf. Only
//              inside the integrators' per-sample step: a tie has probability
//              2^-s and moves a value by half a unit at or below the state's
//              2^-38 resolution either way, and skipping half_away's sign test
//              is worth it there (docs/fixed_point.md, "Rounding").
// Widths: the suffix names the operand and result, e.g. _64to32 takes an
// int64 and returns an int32 (the caller guarantees that the result fits).
// The variants with a restricted shift range (_lt32, _le32) are built from
// the two 32-bit words: a 64-bit shift by a run-time count is a branchy
// libcall-sized sequence on ARMv6-M/v7-M, so the per-sample path keeps to
// counts below 32 and these compile to a few 32-bit shifts.
//
// No function here has undefined behaviour inside its stated domain: only
// non-negative values are shifted right (floor of a negative goes through
// ~v), left shifts are of unsigned values, and every precondition that keeps
// a sum in range is stated. tests/fixed_rounding_test.cpp checks each at the
// edges against __int128 arithmetic.
#pragma once

#include "sora/detail/require_cxx17.hpp"  // first: a clear error below C++17

#include <cstdint>

#include "sora/fixed/int_bits.hpp"

namespace sora::detail {

// ---- floor ---------------------------------------------------------------

/// floor(v / 2^s) for any v and 0 <= s < bits(W). For v < 0 it uses
/// ~v = -1 - v >= 0 and floor(v / 2^s) = -1 - floor(~v / 2^s), so only
/// non-negative values are ever shifted (no implementation-defined
/// behaviour; GCC and Clang compile it to one arithmetic shift).
template <typename W>
constexpr W shift_right_floor(W v, int s) {
  return v >= 0 ? static_cast<W>(v >> s) : static_cast<W>(-1 - ((-1 - v) >> s));
}

/// floor(n / d) for d > 0 and n < d 2^32 (so the quotient fits 32 bits):
/// shift-subtract in 32-bit words, one quotient bit per step. Off the
/// per-sample path (the table step and exact normalisation); it replaces
/// libgcc's 64-bit division, which on Cortex-M0 adds ~470 bytes of flash.
constexpr std::uint32_t div_floor_u64_u32(std::uint64_t n, std::uint32_t d) {
  auto rem = static_cast<std::uint32_t>(n >> 32);  // < d
  auto quo = static_cast<std::uint32_t>(n);
  for (int i = 0; i < 32; ++i) {
    // (rem:quo) << 1; the bit shifted out of rem makes the remainder >= 2^32 > d.
    const bool carry = (rem >> 31) != 0;
    rem = (rem << 1) | (quo >> 31);
    quo <<= 1;
    if (carry || rem >= d) {
      rem -= d;  // wraps back into [0, d) when carry is set
      quo |= 1u;
    }
  }
  return quo;
}

// ---- half away from zero -------------------------------------------------

/// v / 2^s rounded to nearest, ties away from zero, for 0 <= s < bits(W).
/// Precondition: |v| + 2^(s-1) is representable in W (Q leaves at least
/// one bit of headroom; see its static_asserts). The Q-format rounding.
template <typename W>
constexpr W shift_right_half_away(W v, int s) {
  if (s == 0) return v;
  const W half = static_cast<W>(W(1) << (s - 1));
  // v >= 0: floor((v + half) / 2^s). v < 0: floor((v + half - 1) / 2^s),
  // which moves exact ties (v = -(2k+1) * half) down, i.e. away from zero.
  return v >= 0 ? static_cast<W>((v + half) >> s)
                : shift_right_floor(static_cast<W>(v + (half - 1)), s);
}

/// round(v / 2^s) of an unsigned v (ties up, which for a magnitude is away
/// from zero) for any s >= 0: 0 once s >= 64. Used for the binary angle of
/// the table step.
constexpr std::uint64_t shift_right_half_away_u64(std::uint64_t v, int s) {
  if (s >= 64) return 0;
  if (s == 0) return v;
  return (v >> s) + ((v >> (s - 1)) & 1u);
}

/// round(mag / 2^s), ties away from zero, for 0 <= s < 32 when the result
/// fits 32 bits (and mag + 2^(s-1) < 2^64): the magnitudes of the coning
/// step's rotation vector, whose sign is applied afterwards.
constexpr std::uint32_t shift_right_half_away_u64to32_lt32(std::uint64_t mag, int s) {
  const std::uint64_t u = mag + ((std::uint32_t{1} << s) >> 1);
  const auto lo = static_cast<std::uint32_t>(u), hi = static_cast<std::uint32_t>(u >> 32);
  return (lo >> s) | ((hi << 1) << (31 - s));
}

/// num / d rounded to nearest (ties away from zero), for 0 < d < 2^32 and
/// |num| + d/2 < d 2^32 (the rounded quotient fits 32 bits): exactly
/// floor((|num| + floor(d/2)) / d) with its sign. Exact normalisation.
constexpr std::int64_t div_half_away_64_u32(std::int64_t num, std::uint32_t d) {
  const std::int64_t mag = div_floor_u64_u32(abs_u64(num) + d / 2, d);
  return num < 0 ? -mag : mag;
}

// ---- half up (per-sample path only) --------------------------------------

/// floor(v / 2^s + 1/2) for 0 <= s < 63 and |v| + 2^(s-1) < 2^63.
constexpr std::int64_t shift_right_half_up_64(std::int64_t v, int s) {
  if (s == 0) return v;
  return shift_right_floor<std::int64_t>(v + (std::int64_t{1} << (s - 1)), s);
}

/// floor(v / 2^s + 1/2) for 0 <= s < 32 and |v| < 2^62, as int64, from the
/// two 32-bit words ((hi << 1) << (31 - s) keeps every shift count below
/// 32, so s = 0 needs no branch).
constexpr std::int64_t shift_right_half_up_64_lt32(std::int64_t v, int s) {
  const std::uint64_t u = static_cast<std::uint64_t>(v) + ((std::uint32_t{1} << s) >> 1);
  const auto lo = static_cast<std::uint32_t>(u), hi = static_cast<std::uint32_t>(u >> 32);
  const std::uint32_t rlo = (lo >> s) | ((hi << 1) << (31 - s));
  const std::int32_t rhi = shift_right_floor(static_cast<std::int32_t>(hi), s);
  return static_cast<std::int64_t>(
      (static_cast<std::uint64_t>(static_cast<std::uint32_t>(rhi)) << 32) | rlo);
}

/// floor(v / 2^s + 1/2) for any s >= 0 (0 once s >= 63), |v| < 2^62. For
/// s >= 32 the result fits 31 bits: floor(floor(v 2^-(s-1)) / 2 + 1/2),
/// where the inner floor is the high word shifted (s >= 33) or the top 33
/// bits (s = 32).
constexpr std::int64_t shift_right_half_up_64_any(std::int64_t v, int s) {
  if (s < 32) return shift_right_half_up_64_lt32(v, s);
  if (s >= 63) return 0;
  const auto u = static_cast<std::uint64_t>(v);
  const auto hi = static_cast<std::int32_t>(static_cast<std::uint32_t>(u >> 32));
  const std::int64_t t =
      s == 32 ? shift_right_floor(v, 31) : std::int64_t{shift_right_floor(hi, s - 33)};
  return shift_right_floor<std::int64_t>(t + 1, 1);
}

/// v 2^-s rounded as shift_right_half_up_64_any for s >= 0; v 2^-s exactly
/// for s < 0, where the caller guarantees that it fits.
constexpr std::int64_t scale_pow2_half_up_64(std::int64_t v, int s) {
  if (s >= 0) return shift_right_half_up_64_any(v, s);
  return static_cast<std::int64_t>(static_cast<std::uint64_t>(v) << -s);
}

/// floor(v / 2^s + 1/2) for 0 < s < 32 when the result fits int32, from
/// the two 32-bit words of v + 2^(s-1) (the raw path's mantissas).
constexpr std::int32_t shift_right_half_up_64to32(std::int64_t v, int s) {
  const auto u = static_cast<std::uint64_t>(v + std::int64_t{std::int32_t{1} << (s - 1)});
  const auto lo = static_cast<std::uint32_t>(u), hi = static_cast<std::uint32_t>(u >> 32);
  return static_cast<std::int32_t>((lo >> s) | (hi << (32 - s)));
}

/// The same for 0 < s <= 32: the low word is shifted in two steps, so
/// s = 32 needs no branch and no 64-bit variable shift (the normalisation
/// of any rotation vector to 31-bit mantissas).
constexpr std::int32_t shift_right_half_up_64to32_le32(std::int64_t v, int s) {
  const auto u = static_cast<std::uint64_t>(v + (std::int64_t{1} << (s - 1)));
  const auto lo = static_cast<std::uint32_t>(u), hi = static_cast<std::uint32_t>(u >> 32);
  return static_cast<std::int32_t>(((lo >> 1) >> (s - 1)) | (hi << (32 - s)));
}

/// The same for 0 <= s < 32 and |v| < 2^62 (s = 0 included, as in
/// shift_right_half_up_64_lt32): the coning step's roundings to 30 bits.
constexpr std::int32_t shift_right_half_up_64to32_lt32(std::int64_t v, int s) {
  const std::uint64_t u = static_cast<std::uint64_t>(v) + ((std::uint32_t{1} << s) >> 1);
  const auto lo = static_cast<std::uint32_t>(u), hi = static_cast<std::uint32_t>(u >> 32);
  return static_cast<std::int32_t>((lo >> s) | ((hi << 1) << (31 - s)));
}

}  // namespace sora::detail
