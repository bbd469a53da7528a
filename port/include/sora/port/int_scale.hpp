// SPDX-License-Identifier: MIT
// sora::port — the pipeline's scale arithmetic in integers only: the raw
// fast path's k = (rad/s per LSB) * dt and the bias in 1/256 LSB, formed from
// the driver's exact sensitivity ratio and a dt in ns without one floating-
// point operation, so a Cortex-M0 image does not link libgcc's soft double
// (issue 13: 8 KB of an M0+ image) and a timed poll that changes dt costs a
// few integer multiplies, not soft-float calls.
//
// Intermediate values are WideScale: a 64-bit mantissa and a binary
// exponent, products held exactly in 128 bits (two 64-bit halves; only
// 32 x 32 -> 64-bit multiplies, which every core has through libgcc's
// __aeabi_lmul or a native instruction).
#pragma once

#include <cstdint>

#include "sora/fixed/fixed_scale.hpp"

namespace sora::port {

/// value = mantissa * 2^-shift with mantissa in [2^63, 2^64); mantissa 0 is
/// an invalid scale.
struct WideScale {
  std::uint64_t mantissa = 0;
  std::int32_t shift = 0;
  constexpr bool valid() const { return (mantissa >> 63) != 0; }
};

namespace int_scale {

/// pi / 180 / 1e9 (rad per degree per ns-to-s), truncated to 64 bits
/// (computed with 80-digit decimal arithmetic; relative error < 2^-63).
inline constexpr WideScale rad_per_deg_ns{0x99855222df329a84ull, 99};
/// 180 / pi (degrees per radian), truncated to 64 bits (as above).
inline constexpr WideScale deg_per_rad{0xe52ee0d31e0fbdc3ull, 58};

/// An unsigned 128-bit value as two halves.
struct U128 {
  std::uint64_t hi = 0;
  std::uint64_t lo = 0;
};

constexpr U128 mul_64x32(std::uint64_t a, std::uint32_t b) {
  const std::uint64_t lo_part = (a & 0xFFFFFFFFull) * b;
  const std::uint64_t hi_part = (a >> 32) * b;  // < 2^64
  const std::uint64_t lo = lo_part + (hi_part << 32);
  const std::uint64_t carry = lo < lo_part ? 1u : 0u;
  return {(hi_part >> 32) + carry, lo};
}

/// x / d, truncated (d > 0), by 32-bit limbs: each step divides a value
/// below d * 2^32, which fits 64 bits.
constexpr U128 div_u32(U128 x, std::uint32_t d) {
  U128 q{};
  std::uint64_t rem = 0;
  for (int i = 0; i < 4; ++i) {
    const std::uint64_t half = i < 2 ? x.hi : x.lo;
    const std::uint64_t limb = (i % 2 == 0 ? half >> 32 : half) & 0xFFFFFFFFull;
    const std::uint64_t cur = (rem << 32) | limb;
    std::uint64_t& dst = i < 2 ? q.hi : q.lo;
    dst = (dst << 32) | (cur / d);
    rem = cur % d;
  }
  return q;
}

constexpr int bit_length(U128 x) {
  int n = 0;
  std::uint64_t top = x.hi != 0 ? x.hi : x.lo;
  while (top != 0) {
    top >>= 1;
    ++n;
  }
  return x.hi != 0 ? n + 64 : n;
}

/// x >> s for s >= 0 (0 from s = 128 on: every shift below is by 0..63).
constexpr U128 shr(U128 x, int s) {
  if (s == 0) return x;
  if (s >= 128) return {0, 0};
  if (s >= 64) return {0, x.hi >> (s - 64)};
  return {x.hi >> s, (x.lo >> s) | (x.hi << (64 - s))};
}
/// x << s for s >= 0 (bits shifted past 2^128 are lost; 0 from s = 128 on).
constexpr U128 shl(U128 x, int s) {
  if (s == 0) return x;
  if (s >= 128) return {0, 0};
  if (s >= 64) return {x.lo << (s - 64), 0};
  return {(x.hi << s) | (x.lo >> (64 - s)), x.lo << s};
}

/// x * 2^-shift normalised to a WideScale (truncated: relative error below
/// 2^-63). Invalid for x == 0.
constexpr WideScale normalise(U128 x, std::int32_t shift) {
  const int n = bit_length(x);
  if (n == 0) return {};
  const U128 m = n > 64 ? shr(x, n - 64) : shl(x, 64 - n);
  return {m.lo, shift - (n - 64)};
}

/// a * num / den (num, den > 0), as a WideScale; invalid for an invalid a
/// or num or den of 0.
constexpr WideScale mul_div(WideScale a, std::uint32_t num, std::uint32_t den) {
  if (!a.valid() || num == 0 || den == 0) return {};
  // a.mantissa * num < 2^96: shift it to the top of 128 bits before the
  // division so the quotient keeps at least 64 significant bits.
  const U128 p = mul_64x32(a.mantissa, num);
  const int up = 128 - bit_length(p);
  return normalise(div_u32(shl(p, up), den), a.shift + up);
}

/// x * 2^-shift rounded to nearest (ties up) to at most 31 significant bits,
/// as the FixedScale the fixed integrator takes; invalid for x == 0 or out
/// of FixedScale's range.
constexpr FixedScale to_fixed_scale(U128 x, std::int32_t shift) {
  const int n = bit_length(x);
  if (n == 0) return {};
  std::uint64_t m = 0;
  std::int32_t s = shift;
  if (n > 31) {
    const int drop = n - 31;  // keep 31 bits, round on the first dropped one
    const U128 kept = shr(x, drop - 1);
    m = ((kept.lo & 0xFFFFFFFFull) + 1) >> 1;
    s -= drop;
    if (m == (std::uint64_t{1} << 31)) {
      m >>= 1;
      --s;
    }
  } else {
    m = x.lo << (31 - n);
    s += 31 - n;
  }
  const FixedScale f{static_cast<std::uint32_t>(m), s};
  return f.valid() ? f : FixedScale{};
}

/// c * n (n a count of ns, say) as a FixedScale, rounded once; invalid for
/// an invalid c or n == 0.
constexpr FixedScale times(WideScale c, std::uint32_t n) {
  if (!c.valid() || n == 0) return {};
  return to_fixed_scale(mul_64x32(c.mantissa, n), c.shift);
}

/// |x| for x = float_bits' value times c, rounded to the nearest integer
/// (ties up), as an int64 with the sign of x; false (out untouched) for a
/// NaN/Inf x or a result of 2^62 or more in magnitude. Integer decoding of
/// an IEEE-754 binary32 (sign, 8-bit exponent, 23-bit fraction).
constexpr bool float_times_rounded(std::uint32_t float_bits, WideScale c, std::int64_t& out) {
  const std::uint32_t exp_bits = (float_bits >> 23) & 0xFFu;
  if (exp_bits == 0xFFu || !c.valid()) return false;
  std::uint32_t frac = float_bits & 0x7FFFFFu;
  // value = frac * 2^(exp - 150) for a normal number (with the hidden bit),
  // frac * 2^-149 for a subnormal one.
  std::int32_t e = -149;
  if (exp_bits != 0) {
    frac |= 0x800000u;
    e = static_cast<std::int32_t>(exp_bits) - 150;
  }
  if (frac == 0) {
    out = 0;
    return true;
  }
  // |x| = frac * c.mantissa * 2^(e - c.shift): round at right shift s.
  const U128 p = mul_64x32(c.mantissa, frac);
  const std::int32_t s = c.shift - e;
  std::uint64_t mag = 0;
  if (s <= 0) {
    if (bit_length(p) - s > 62) return false;
    mag = shl(p, -s).lo;
  } else if (s > 127) {
    mag = 0;
  } else {
    const U128 half_up = shr(p, s - 1);  // one more bit than the result, to round
    if (bit_length(half_up) > 63) return false;
    mag = (half_up.lo + 1) >> 1;
  }
  if (mag >= (std::uint64_t{1} << 62)) return false;
  const auto v = static_cast<std::int64_t>(mag);
  out = (float_bits >> 31) != 0 ? -v : v;
  return true;
}

/// A WideScale as a double (for double integrators on the host; rounds the
/// mantissa to 53 bits). 0 for an invalid scale.
constexpr double to_double(WideScale w) {
  if (!w.valid()) return 0.0;
  double v = static_cast<double>(w.mantissa);
  for (std::int32_t i = 0; i < w.shift; ++i) v *= 0.5;
  for (std::int32_t i = 0; i > w.shift; --i) v *= 2.0;
  return v;
}

}  // namespace int_scale
}  // namespace sora::port
