// SPDX-License-Identifier: MIT
// sora target tests — the deterministic inputs shared by the target test image
// and the host program that generates its reference values
// (gen_reference.cpp). Integer arithmetic only, so host and target see the
// same numbers bit for bit.
#pragma once

#include <cstdint>

namespace sora_target {

/// A 32-bit integer hash (good avalanche; used as random-access noise).
constexpr std::uint32_t mix32(std::uint32_t v) {
  v ^= v >> 16;
  v *= 0x7feb352du;
  v ^= v >> 15;
  v *= 0x846ca68bu;
  v ^= v >> 16;
  return v;
}

/// Triangle wave of period 2*half (samples) between -amp and +amp.
constexpr std::int32_t triangle(std::uint32_t i, std::uint32_t half, std::int32_t amp) {
  const std::uint32_t p = i % (2 * half);
  const std::int32_t ramp = static_cast<std::int32_t>(p < half ? p : 2 * half - p);  // 0..half
  return static_cast<std::int32_t>(
      (static_cast<std::int64_t>(2 * ramp - static_cast<std::int32_t>(half)) * amp) /
      static_cast<std::int32_t>(half));
}

struct RawGyro {
  std::int16_t x, y, z;
};

/// Sample i of a 16-bit gyro stream: slowly varying rates on all three axes
/// (up to ~900 deg/s at the scale below) plus +-256 LSB of noise.
constexpr RawGyro scenario_raw(std::uint32_t i) {
  const std::uint32_t h = mix32(i * 3u + 1u);
  const auto noise = [](std::uint32_t bits) {
    return static_cast<std::int32_t>(bits & 511u) - 256;
  };
  const std::int32_t x = triangle(i, 700, 12000) + noise(h);
  const std::int32_t y = triangle(i + 333, 1100, -9000) + noise(h >> 9);
  const std::int32_t z = 4000 + triangle(i, 2900, 7000) + noise(h >> 18);
  return {static_cast<std::int16_t>(x), static_cast<std::int16_t>(y), static_cast<std::int16_t>(z)};
}

/// Gyro scale of the scenario: 2000 deg/s full scale (32768 LSB) at 1 kHz,
/// k = (2000 * pi / 180 / 32768) rad/s per LSB * 1e-3 s.
inline constexpr double kRawScaleRadPerLsb =
    2000.0 * 3.14159265358979323846 / 180.0 / 32768.0 * 1e-3;

/// The rate path's input: rate = raw * kRateQ24PerLsb in Q8.24 rad/s (an
/// integer, so host and target agree), held for dt = 1 ms.
inline constexpr std::int32_t kRateQ24PerLsb =
    static_cast<std::int32_t>(kRawScaleRadPerLsb / 1e-3 * 16777216.0 + 0.5);
inline constexpr double kDtS = 1e-3;

/// Integrator run length and checkpoint spacing (samples).
inline constexpr std::uint32_t kIntegratorSamples = 5000;
inline constexpr std::uint32_t kCheckpointEvery = 1000;
inline constexpr std::uint32_t kCheckpoints = kIntegratorSamples / kCheckpointEvery;

/// Rotation vectors (rad) for the conversion tests, away from gimbal lock.
struct Phi {
  double x, y, z;
};
// clang-format off
inline constexpr Phi kConversionPhis[] = {
    {0.75, 0.90, 0.60},  {1e-4, -2e-4, 3e-5}, {-1.2, 0.3, 0.4}, {0.1, -0.2, 2.9},
    {2.0, 1.0, -0.5},    {-0.3, -0.6, -0.9},  {0.0, 0.0, 1.5},  {0.5, 0.0, 0.0},
};
// clang-format on
inline constexpr int kConversionCount = sizeof(kConversionPhis) / sizeof(kConversionPhis[0]);

/// Binary angles of the sin/cos reference sweep: 1024 angles spread over the
/// whole turn with odd low bits, so no two share an offset within a segment.
inline constexpr int kSinCosRefCount = 1024;
constexpr std::uint32_t sincos_ref_angle(std::uint32_t k) {
  return k * 4194304u + k * 12345u + 7u;
}

/// The bit-identity sweep: 65536 binary angles, every table segment many times.
inline constexpr std::uint32_t kSinCosHashCount = 65536;
constexpr std::uint32_t sincos_hash_angle(std::uint32_t j) {
  return j * 65537u + (mix32(j) & 0xFFFFu);
}

/// atan2 reference points (int32 y, x).
inline constexpr int kAtan2RefCount = 64;
constexpr std::int32_t atan2_ref_y(std::uint32_t k) {
  return static_cast<std::int32_t>(mix32(2 * k + 11u));
}
constexpr std::int32_t atan2_ref_x(std::uint32_t k) {
  return static_cast<std::int32_t>(mix32(2 * k + 12u));
}

/// Norm-drift run of the fixed integrator: samples, and the raw-scale
/// multiplier (8x: rates up to ~7000 deg/s).
inline constexpr std::uint32_t kFixedDriftSamples = 100000;
inline constexpr double kDriftScaleFactor = 8.0;

/// FNV-1a over 32-bit words.
struct Fnv1a {
  std::uint32_t h = 2166136261u;
  constexpr void add(std::uint32_t w) {
    for (int b = 0; b < 4; ++b) {
      h ^= (w >> (8 * b)) & 0xFFu;
      h *= 16777619u;
    }
  }
};

}  // namespace sora_target
