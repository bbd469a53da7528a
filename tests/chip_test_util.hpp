// SPDX-License-Identifier: MIT
// What the chip-model tests share: a rate input that is a known function of
// time (recording when the chip sampled it), single-register access without
// wire framing, and the sample-accounting identity every model keeps.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include <gtest/gtest.h>

#include "sora/sim/chip/chip_model.hpp"
#include "sora/sim/chip/rate_input.hpp"
#include "sora/status.hpp"

namespace sora::sim::chip::test {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kRadPerDeg = kPi / 180.0;

/// rate(t) = base + slope * t per axis (deg/s, t in s), recording the time
/// of every sample the chip took (the first 4096) and how many it took.
class RecordingRate final : public RateInput {
 public:
  Vec3d base_dps{};
  Vec3d slope_dps_per_s{};
  std::uint64_t times[4096] = {};
  std::size_t count = 0;
  std::uint64_t last_t_ns = 0;
  Vec3d rate_rad_s(std::uint64_t t_ns) override {
    if (count < 4096) times[count] = t_ns;
    ++count;
    last_t_ns = t_ns;
    return dps_at(t_ns) * kRadPerDeg;
  }
  Vec3d dps_at(std::uint64_t t_ns) const {
    const double t = static_cast<double>(t_ns) * 1e-9;
    return {base_dps.x + slope_dps_per_s.x * t, base_dps.y + slope_dps_per_s.y * t,
            base_dps.z + slope_dps_per_s.z * t};
  }
};

/// What a 16-bit output register holds for a value in LSB: rounded to
/// nearest (std::round: ties away from zero), saturated at the int16 rails.
inline std::int16_t rounded_counts(double value_lsb) {
  const double v = std::round(value_lsb);
  if (v > 32767.0) return 32767;
  if (v < -32768.0) return -32768;
  return static_cast<std::int16_t>(v);
}
/// Two's complement 16-bit from little-endian / big-endian bytes.
inline std::int16_t le(const std::uint8_t* p) {
  return static_cast<std::int16_t>(static_cast<std::int32_t>(p[0] | (p[1] << 8)) -
                                   ((p[1] & 0x80) != 0 ? 65536 : 0));
}
inline std::int16_t be(const std::uint8_t* p) {
  return static_cast<std::int16_t>(static_cast<std::int32_t>((p[0] << 8) | p[1]) -
                                   ((p[0] & 0x80) != 0 ? 65536 : 0));
}

/// One register, one transaction, no framing.
inline std::uint8_t rd(ChipModel& c, std::uint8_t reg) {
  std::uint8_t v[1] = {0};
  EXPECT_EQ(c.read_registers(reg, v), Status::ok);
  return v[0];
}
inline void wr(ChipModel& c, std::uint8_t reg, std::uint8_t value) {
  const std::uint8_t v[1] = {value};
  ASSERT_EQ(c.write_registers(reg, v), Status::ok);
}

/// Every sample the sensor generated was read out, is still held, or was dropped.
template <typename Model>
void expect_accounting(const Model& m) {
  EXPECT_EQ(m.sensor().samples(), m.samples_read() + m.samples_held() + m.samples_dropped())
      << "generated == read + held + dropped";
}

}  // namespace sora::sim::chip::test
