// SPDX-License-Identifier: MIT
// sora::sim — small seeded pseudo-random generators, bit-identical everywhere.
//
// <random>'s engines are portable but its distributions are not (the standard
// leaves their algorithms to the implementation), so the simulator draws from
// these instead and converts to doubles itself. Both generators use only
// 64-bit unsigned arithmetic (wrap-around is defined) and shifts.
//
//  * SplitMix64 (G. Steele, D. Lea, C. Flood, "Fast splittable pseudorandom
//    number generators", OOPSLA 2014; the constants are those of Vigna's
//    public-domain splitmix64.c). Used to expand one 64-bit seed into a state.
//  * Xoshiro256** (D. Blackman, S. Vigna, "Scrambled linear pseudorandom
//    number generators", ACM TOMS 47(4), 2021). The simulator's generator;
//    state seeded from SplitMix64 as the authors recommend.
#pragma once

#include <cstdint>

#include "sora/scalar.hpp"

namespace sora::sim {

class SplitMix64 {
 public:
  explicit constexpr SplitMix64(std::uint64_t seed) : state_(seed) {}

  constexpr std::uint64_t next() {
    state_ += 0x9E3779B97F4A7C15u;
    std::uint64_t z = state_;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9u;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBu;
    return z ^ (z >> 31);
  }

 private:
  std::uint64_t state_;
};

class Xoshiro256StarStar {
 public:
  /// The four state words are the first four SplitMix64(seed) outputs (never
  /// all zero: SplitMix64 is a bijection of its counter, which differs each
  /// call).
  explicit constexpr Xoshiro256StarStar(std::uint64_t seed) {
    SplitMix64 expand(seed);
    for (std::uint64_t& word : s_) word = expand.next();
  }

  constexpr std::uint64_t next() {
    const std::uint64_t result = rotl(s_[1] * 5u, 7) * 9u;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  /// Uniform double in [0, 1): the top 53 bits times 2^-53, so every value is
  /// a multiple of 2^-53 and the conversion is exact.
  constexpr double uniform01() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

  /// Uniform double in [lo, hi) (lo + (hi - lo) u; for lo < hi).
  constexpr double uniform(double lo, double hi) { return lo + (hi - lo) * uniform01(); }

 private:
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

  std::uint64_t s_[4] = {};
};

}  // namespace sora::sim
