// SPDX-License-Identifier: MIT
// sora/fixed/rounding.hpp: every helper at the edges of its stated domain
// (negative values, exact ties, INT_MIN/INT64_MIN, shift 0 and the largest
// shift) against an independent reference in __int128 arithmetic, where
// floor, half-up and half-away are written from their definitions.

#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "sora/fixed/rounding.hpp"

namespace sora {
namespace {

__extension__ typedef __int128 i128;  // NOLINT: the reference's width
__extension__ typedef unsigned __int128 u128;

// floor(v / 2^s) for any v, from C++'s truncating division.
i128 ref_floor(i128 v, int s) {
  const i128 d = i128{1} << s;
  i128 q = v / d;
  if (v % d != 0 && v < 0) q -= 1;
  return q;
}
// floor(v / 2^s + 1/2) = floor((2v + 2^s) / 2^(s+1)).
i128 ref_half_up(i128 v, int s) {
  return ref_floor(2 * v + (i128{1} << s), s + 1);
}
// Ties away from zero: the magnitude rounded half up, with v's sign.
i128 ref_half_away(i128 v, int s) {
  return v < 0 ? -ref_half_up(-v, s) : ref_half_up(v, s);
}

// Candidate values for shift s: zero, units, the exact ties and their
// neighbours at small and large multiples, the type's extremes, and a
// seeded random sample at every magnitude. Callers filter by the domain.
std::vector<i128> candidates(int s, int bits) {
  std::vector<i128> out = {0, 1, -1, 2, -2, 3, -3};
  const i128 unit = i128{1} << s;
  const i128 half = s > 0 ? unit / 2 : 0;
  const i128 top = (i128{1} << (bits - 1));
  for (const i128 k : {i128{0}, i128{1}, i128{2}, i128{12345}, (top / unit) - 1, top / unit}) {
    for (const i128 base : {k * unit + half, k * unit}) {
      for (const i128 d : {i128{-1}, i128{0}, i128{1}}) {
        out.push_back(base + d);
        out.push_back(-(base + d));
      }
    }
  }
  for (const i128 e : {top - 1, -top, -top + 1, top / 2, -top / 2, top / 4 - 1, -(top / 4) + 1})
    out.push_back(e);
  std::mt19937_64 rng(0x5a6f5261u + static_cast<unsigned>(s));
  for (int m = 1; m < bits; ++m) {
    const auto r = static_cast<i128>(rng() >> (64 - m));
    out.push_back(r);
    out.push_back(-r);
  }
  return out;
}

bool fits(i128 v, int bits) {
  return v >= -(i128{1} << (bits - 1)) && v < (i128{1} << (bits - 1));
}

TEST(FixedRounding, ShiftRightFloor32And64) {
  for (int s = 0; s < 32; ++s) {
    for (const i128 v : candidates(s, 32)) {
      if (!fits(v, 32)) continue;
      EXPECT_EQ(detail::shift_right_floor(static_cast<std::int32_t>(v), s), ref_floor(v, s))
          << static_cast<long long>(v) << " >> " << s;
    }
  }
  EXPECT_EQ(detail::shift_right_floor(INT32_MIN, 31), -1);
  EXPECT_EQ(detail::shift_right_floor(INT32_MIN, 0), INT32_MIN);
  for (int s = 0; s < 64; ++s) {
    for (const i128 v : candidates(s, 64)) {
      if (!fits(v, 64)) continue;
      EXPECT_EQ(detail::shift_right_floor(static_cast<std::int64_t>(v), s), ref_floor(v, s))
          << static_cast<long long>(v) << " >> " << s;
    }
  }
  EXPECT_EQ(detail::shift_right_floor(INT64_MIN, 63), -1);
}

// Domain: 0 <= s < bits and |v| + 2^(s-1) representable.
TEST(FixedRounding, ShiftRightHalfAway32And64) {
  for (int s = 0; s < 32; ++s) {
    for (const i128 v : candidates(s, 32)) {
      const i128 mag = v < 0 ? -v : v;
      if (!fits(v, 32) || !fits(mag + (s > 0 ? i128{1} << (s - 1) : 0), 32)) continue;
      EXPECT_EQ(detail::shift_right_half_away(static_cast<std::int32_t>(v), s), ref_half_away(v, s))
          << static_cast<long long>(v) << " >> " << s;
    }
  }
  for (int s = 0; s < 64; ++s) {
    for (const i128 v : candidates(s, 64)) {
      const i128 mag = v < 0 ? -v : v;
      if (!fits(v, 64) || !fits(mag + (s > 0 ? i128{1} << (s - 1) : 0), 64)) continue;
      EXPECT_EQ(detail::shift_right_half_away(static_cast<std::int64_t>(v), s), ref_half_away(v, s))
          << static_cast<long long>(v) << " >> " << s;
    }
  }
  // Ties, both signs: away from zero.
  EXPECT_EQ(detail::shift_right_half_away(std::int32_t{3}, 1), 2);
  EXPECT_EQ(detail::shift_right_half_away(std::int32_t{-3}, 1), -2);
  EXPECT_EQ(detail::shift_right_half_away(std::int32_t{-1}, 1), -1);
  EXPECT_EQ(detail::shift_right_half_away(INT32_MIN, 0), INT32_MIN);
  EXPECT_EQ(detail::shift_right_half_away(INT32_MIN, 31), -1);  // -2^31 / 2^31, exact
}

// Unsigned magnitudes: any s (0 once s >= 64), ties up (= away from zero).
TEST(FixedRounding, ShiftRightHalfAwayU64) {
  const std::uint64_t values[] = {0,
                                  1,
                                  2,
                                  3,
                                  0x7FFFFFFFu,
                                  0x80000000u,
                                  0xFFFFFFFFull,
                                  0x100000000ull,
                                  0x8000000000000000ull,
                                  0x7FFFFFFFFFFFFFFFull,
                                  UINT64_MAX,
                                  UINT64_MAX - 1,
                                  0x123456789ABCDEFull};
  for (int s = 0; s < 70; ++s) {
    for (const std::uint64_t v : values) {
      // The helper's domain: 0 once s >= 64 (its callers shift far less).
      const u128 expect = s >= 64 ? 0 : (u128{v} + (s > 0 ? u128{1} << (s - 1) : 0)) >> s;
      EXPECT_EQ(u128{detail::shift_right_half_away_u64(v, s)}, expect) << v << " >> " << s;
    }
  }
  EXPECT_EQ(detail::shift_right_half_away_u64(3, 1), 2u);            // tie 1.5 -> 2
  EXPECT_EQ(detail::shift_right_half_away_u64(UINT64_MAX, 63), 2u);  // 1.99.. -> 2
}

// round(mag / 2^s), 0 <= s < 32, mag + 2^(s-1) < 2^64, result < 2^32.
TEST(FixedRounding, ShiftRightHalfAwayU64To32Lt32) {
  for (int s = 0; s < 32; ++s) {
    for (const i128 c : candidates(s, 64)) {
      if (c < 0) continue;
      const u128 mag = static_cast<u128>(c);
      const u128 want = (mag + (s > 0 ? u128{1} << (s - 1) : 0)) >> s;
      if (want >> 32 != 0) continue;
      EXPECT_EQ(
          u128{detail::shift_right_half_away_u64to32_lt32(static_cast<std::uint64_t>(mag), s)},
          want)
          << static_cast<unsigned long long>(mag) << " >> " << s;
    }
  }
  EXPECT_EQ(detail::shift_right_half_away_u64to32_lt32(0xFFFFFFFFull, 0), 0xFFFFFFFFu);
  EXPECT_EQ(detail::shift_right_half_away_u64to32_lt32((0xFFFFFFFFull << 31) + 0x3FFFFFFFull, 31),
            0xFFFFFFFFu);
}

// floor(v / 2^s + 1/2) with an int64 result: s < 63, |v| + 2^(s-1) < 2^63.
TEST(FixedRounding, ShiftRightHalfUp64) {
  for (int s = 0; s < 63; ++s) {
    for (const i128 v : candidates(s, 64)) {
      const i128 mag = v < 0 ? -v : v;
      if (!fits(v, 64) || !fits(mag + (s > 0 ? i128{1} << (s - 1) : 0), 64)) continue;
      EXPECT_EQ(detail::shift_right_half_up_64(static_cast<std::int64_t>(v), s), ref_half_up(v, s))
          << static_cast<long long>(v) << " >> " << s;
    }
  }
  EXPECT_EQ(detail::shift_right_half_up_64(-3, 1), -1);  // tie -1.5 -> -1 (up, not away)
  EXPECT_EQ(detail::shift_right_half_up_64(3, 1), 2);
}

// The word-built variants: |v| < 2^62.
TEST(FixedRounding, ShiftRightHalfUp64Lt32AnyAndScalePow2) {
  const i128 lim = i128{1} << 62;
  for (int s = 0; s < 70; ++s) {
    for (const i128 v : candidates(s < 63 ? s : 62, 64)) {
      if (v >= lim || v <= -lim) continue;
      const auto v64 = static_cast<std::int64_t>(v);
      const i128 want = s >= 63 ? 0 : ref_half_up(v, s);
      if (s < 32) {
        EXPECT_EQ(detail::shift_right_half_up_64_lt32(v64, s), want)
            << static_cast<long long>(v) << " >> " << s;
      }
      // _any: 0 once s >= 63 (|v| < 2^62 rounds to 0 there).
      EXPECT_EQ(detail::shift_right_half_up_64_any(v64, s), want)
          << static_cast<long long>(v) << " >> " << s;
      EXPECT_EQ(detail::scale_pow2_half_up_64(v64, s), want);
    }
  }
  // Negative s: an exact scaling up, where it fits.
  for (int s = 1; s < 40; ++s) {
    for (const std::int64_t v :
         {std::int64_t{1}, std::int64_t{-1}, std::int64_t{-12345}, std::int64_t{1} << 20}) {
      const i128 want = i128{v} * (i128{1} << s);
      if (!fits(want, 64)) continue;
      EXPECT_EQ(detail::scale_pow2_half_up_64(v, -s), want) << v << " << " << s;
    }
  }
}

// int64 -> int32, half up; each variant on its own shift range, whenever the
// result fits int32 (and |v| < 2^62 for _lt32).
TEST(FixedRounding, ShiftRightHalfUp64To32Variants) {
  for (int s = 0; s <= 32; ++s) {
    for (const i128 v : candidates(s, 64)) {
      if (!fits(v, 64) || v >= (i128{1} << 62) || v <= -(i128{1} << 62)) continue;
      const i128 want = ref_half_up(v, s);
      if (!fits(want, 32)) continue;
      const auto v64 = static_cast<std::int64_t>(v);
      if (s >= 1 && s <= 31) {
        EXPECT_EQ(detail::shift_right_half_up_64to32(v64, s), want)
            << static_cast<long long>(v) << " >> " << s;
      }
      if (s >= 1) {
        EXPECT_EQ(detail::shift_right_half_up_64to32_le32(v64, s), want)
            << static_cast<long long>(v) << " >> " << s;
      }
      if (s <= 31) {
        EXPECT_EQ(detail::shift_right_half_up_64to32_lt32(v64, s), want)
            << static_cast<long long>(v) << " >> " << s;
      }
    }
  }
  // INT32_MIN and INT32_MAX as results, and the ties just inside them.
  EXPECT_EQ(detail::shift_right_half_up_64to32(std::int64_t{INT32_MIN} * 2, 1), INT32_MIN);
  EXPECT_EQ(detail::shift_right_half_up_64to32_le32(std::int64_t{INT32_MAX} << 32, 32), INT32_MAX);
  EXPECT_EQ(detail::shift_right_half_up_64to32_le32(INT64_MIN, 32), INT32_MIN);
  EXPECT_EQ(detail::shift_right_half_up_64to32_lt32(std::int64_t{INT32_MIN}, 0), INT32_MIN);
}

// floor(n / d) and the half-away quotient, over their stated domains.
TEST(FixedRounding, Divisions) {
  const std::uint32_t divisors[] = {1, 2, 3, 7, 0x7FFFFFFFu, 0x80000000u, 0xFFFFFFFFu, 1000000007u};
  std::mt19937_64 rng(20111);
  for (const std::uint32_t d : divisors) {
    std::vector<std::uint64_t> ns = {0,
                                     1,
                                     d - 1u,
                                     d,
                                     std::uint64_t{d} + 1,
                                     (std::uint64_t{d} << 32) - 1,
                                     (std::uint64_t{d} << 31),
                                     std::uint64_t{d} * 12345u};
    for (int i = 0; i < 50; ++i) ns.push_back(rng() % (std::uint64_t{d} << 32));
    for (const std::uint64_t n : ns) {
      if (n >= (std::uint64_t{d} << 32) && d != 0) continue;
      EXPECT_EQ(detail::div_floor_u64_u32(n, d), n / d) << n << " / " << d;
      // |num| + d/2 < d 2^32.
      for (const std::int64_t num :
           {static_cast<std::int64_t>(n / 2), -static_cast<std::int64_t>(n / 2)}) {
        const i128 mag = num < 0 ? -i128{num} : i128{num};
        if (mag + d / 2 >= (i128{d} << 32)) continue;
        // Half away: the magnitude's floor((2|num| + d) / 2d), with num's sign.
        const i128 q = (2 * mag + d) / (2 * i128{d});
        EXPECT_EQ(detail::div_half_away_64_u32(num, d), num < 0 ? -q : q) << num << " / " << d;
      }
    }
  }
  EXPECT_EQ(detail::div_half_away_64_u32(-3, 2), -2);  // tie -1.5 -> -2
  EXPECT_EQ(detail::div_half_away_64_u32(3, 2), 2);
  EXPECT_EQ(detail::div_half_away_64_u32(5, 10), 1);  // d even: floor(d/2) is the exact half
  EXPECT_EQ(detail::div_half_away_64_u32(-5, 10), -1);
}

}  // namespace
}  // namespace sora
