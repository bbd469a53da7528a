// SPDX-License-Identifier: MIT
// sora — exact 32 x 32 -> 64-bit products (detail::mul_wide, mul_wide_u),
// the same on every core: one SMULL/UMULL on Cortex-M3/M4/M7, four MULS
// from 16-bit halves on Cortex-M0/M0+ (where GCC would otherwise call
// libgcc's 64 x 64 __aeabi_lmul). Shared by the fixed-point integrator and
// the table sin/cos (sora/fixed/trig.hpp).
#pragma once

#include "sora/detail/require_cxx17.hpp"  // first: a clear error below C++17

#include <cstdint>

#include "sora/detail/compiler.hpp"
#include "sora/fixed/rounding.hpp"

namespace sora {
namespace detail {

// Exact 32 x 32 -> 64-bit products. Cortex-M3/M4/M7 have SMULL/UMULL (one
// instruction); ARMv6-M (Cortex-M0/M0+) has only MULS (32 x 32 -> low 32),
// where GCC would call __aeabi_lmul, a 64 x 64 multiply. There the product is
// formed from 16-bit halves, a = ah 2^16 + al with al in [0, 2^16):
//   a b = ah bh 2^32 + (ah bl + al bh) 2^16 + al bl,
// every partial product fitting 32 bits (|ah bl| < 2^31, al bl < 2^32), so
// the result is exact and the same on every core (SORA_MUL_HALVES forces the
// halves on the host, for the tests).
#if defined(__ARM_ARCH_6M__) || defined(SORA_MUL_HALVES)
inline constexpr bool kMulHalves = true;
#else
inline constexpr bool kMulHalves = false;
#endif

SORA_DETAIL_MUL_HALVES_ATTR constexpr std::int64_t mul_wide_halves(std::int32_t a, std::int32_t b) {
  const std::uint32_t al = static_cast<std::uint32_t>(a) & 0xFFFFu;
  const std::uint32_t bl = static_cast<std::uint32_t>(b) & 0xFFFFu;
  const std::int32_t ah = shift_right_floor<std::int32_t>(a, 16);
  const std::int32_t bh = shift_right_floor<std::int32_t>(b, 16);
  // hi:lo = ah bh 2^32 + al bl, then each cross term t = ah bl, al bh
  // (|t| < 2^31) added as t 2^16 with the carry out of the low word.
  std::uint32_t lo = al * bl;
  std::int32_t hi = ah * bh;  // |ah bh| <= 2^30
  const std::int32_t cross[2] = {ah * static_cast<std::int32_t>(bl),
                                 static_cast<std::int32_t>(al) * bh};
  for (const std::int32_t t : cross) {
    const std::uint32_t add = static_cast<std::uint32_t>(t) << 16;
    const std::uint32_t sum = lo + add;
    // |hi| stays below 2^31: the exact product is below 2^62.
    hi += shift_right_floor<std::int32_t>(t, 16) + (sum < lo ? 1 : 0);
    lo = sum;
  }
  return static_cast<std::int64_t>((std::uint64_t{static_cast<std::uint32_t>(hi)} << 32) | lo);
}

SORA_DETAIL_MUL_HALVES_ATTR constexpr std::uint64_t mul_wide_halves_u(std::uint32_t a,
                                                                      std::uint32_t b) {
  const std::uint32_t al = a & 0xFFFFu, ah = a >> 16, bl = b & 0xFFFFu, bh = b >> 16;
  // As above, unsigned: the cross terms are below 2^32.
  std::uint32_t lo = al * bl;
  std::uint32_t hi = ah * bh;
  const std::uint32_t cross[2] = {ah * bl, al * bh};
  for (const std::uint32_t t : cross) {
    const std::uint32_t sum = lo + (t << 16);
    hi += (t >> 16) + (sum < lo ? 1u : 0u);  // the exact product is below 2^64
    lo = sum;
  }
  return (std::uint64_t{hi} << 32) | lo;
}

// The same products on ARMv6-M as 17 inline instructions, the halves
// scheme above written out (GCC's own code for it takes ~33 and a call):
//   ah = a >> 16, al = a & 0xFFFF (likewise b); lo = al bl; hi = ah bh;
//   each cross term t (al bh, ah bl; |t| < 2^31) is added as
//   lo += t << 16, hi += (t >> 16) + carry.
// Used outside constant evaluation only; the tests check the C form above
// on the host and the target tests check these results against the host's.
#ifdef SORA_THUMB1_MUL
inline std::int64_t mul_wide_thumb1(std::int32_t a, std::int32_t b) {
  std::int32_t ah = 0, bh = 0;
  std::uint32_t lo = 0;
  __asm__(
      ".syntax unified\n\t"  // GCC hands Thumb-1 inline asm to the assembler in divided syntax
      "asrs %[ah], %[a], #16\n\t"
      "uxth %[a], %[a]\n\t"
      "asrs %[bh], %[b], #16\n\t"
      "uxth %[b], %[b]\n\t"
      "movs %[lo], %[a]\n\t"
      "muls %[lo], %[b]\n\t"   // al bl
      "muls %[a], %[bh]\n\t"   // al bh
      "muls %[b], %[ah]\n\t"   // ah bl
      "muls %[ah], %[bh]\n\t"  // ah bh
      "lsls %[bh], %[a], #16\n\t"
      "asrs %[a], %[a], #16\n\t"
      "adds %[lo], %[bh]\n\t"
      "adcs %[ah], %[a]\n\t"
      "lsls %[bh], %[b], #16\n\t"
      "asrs %[b], %[b], #16\n\t"
      "adds %[lo], %[bh]\n\t"
      "adcs %[ah], %[b]\n\t"
      ".syntax divided"
      : [a] "+l"(a), [b] "+l"(b), [ah] "=&l"(ah), [bh] "=&l"(bh), [lo] "=&l"(lo)
      :
      : "cc");
  return static_cast<std::int64_t>((std::uint64_t{static_cast<std::uint32_t>(ah)} << 32) | lo);
}
inline std::uint64_t mul_wide_u_thumb1(std::uint32_t a, std::uint32_t b) {
  std::uint32_t ah = 0, bh = 0, lo = 0;
  __asm__(
      ".syntax unified\n\t"
      "lsrs %[ah], %[a], #16\n\t"
      "uxth %[a], %[a]\n\t"
      "lsrs %[bh], %[b], #16\n\t"
      "uxth %[b], %[b]\n\t"
      "movs %[lo], %[a]\n\t"
      "muls %[lo], %[b]\n\t"
      "muls %[a], %[bh]\n\t"
      "muls %[b], %[ah]\n\t"
      "muls %[ah], %[bh]\n\t"
      "lsls %[bh], %[a], #16\n\t"
      "lsrs %[a], %[a], #16\n\t"
      "adds %[lo], %[bh]\n\t"
      "adcs %[ah], %[a]\n\t"
      "lsls %[bh], %[b], #16\n\t"
      "lsrs %[b], %[b], #16\n\t"
      "adds %[lo], %[bh]\n\t"
      "adcs %[ah], %[b]\n\t"
      ".syntax divided"
      : [a] "+l"(a), [b] "+l"(b), [ah] "=&l"(ah), [bh] "=&l"(bh), [lo] "=&l"(lo)
      :
      : "cc");
  return (std::uint64_t{ah} << 32) | lo;
}
#endif

constexpr std::int64_t mul_wide(std::int32_t a, std::int32_t b) {
  if constexpr (kMulHalves) {
#ifdef SORA_THUMB1_MUL
    if (!is_constant_evaluated()) return mul_wide_thumb1(a, b);
#endif
    return mul_wide_halves(a, b);
  } else {
    return std::int64_t{a} * b;
  }
}

constexpr std::uint64_t mul_wide_u(std::uint32_t a, std::uint32_t b) {
  if constexpr (kMulHalves) {
#ifdef SORA_THUMB1_MUL
    if (!is_constant_evaluated()) return mul_wide_u_thumb1(a, b);
#endif
    return mul_wide_halves_u(a, b);
  } else {
    return std::uint64_t{a} * b;
  }
}

// round(a b / 2^32) for unsigned a, b: the high word of the rounded product.
constexpr std::uint32_t mul_hi_round(std::uint32_t a, std::uint32_t b) {
  return static_cast<std::uint32_t>((mul_wide_u(a, b) + 0x80000000u) >> 32);
}

// v, with everything the compiler knew about its value forgotten (no code):
// keeps GCC on Thumb-2 from turning a product with a known non-negative
// operand into UMULL plus a sign correction instead of one SMULL.
#ifdef SORA_OPAQUE_I32
inline std::int32_t opaque_i32(std::int32_t v) {
  __asm__("" : "+r"(v));
  return v;
}
#endif

}  // namespace detail
}  // namespace sora
