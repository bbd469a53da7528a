// SPDX-License-Identifier: MIT
// sora::sim — quantised 16-bit gyro model: rate (rad/s) <-> raw counts.
//
// The model is a MEMS gyro's output register: one signed 16-bit two's
// complement word per axis, counts = round(rate_dps * sensitivity), saturated
// to [-32768, 32767]. Default sensitivity: 16.4 LSB/(deg/s), the +-2000 deg/s
// range of
//   * TDK InvenSense ICM-42688-P (DS-000347, section 3.1, Table 1 "Gyroscope
//     specifications": GYRO_FS_SEL = 0, sensitivity scale factor 16.4 LSB/dps);
//   * InvenSense MPU-6500 / MPU-6000 (PS-MPU-6500A-01 section 3.1;
//     PS-MPU-6000A-00 rev 3.4 section 6.1: FS_SEL = 3, 16.4 LSB/(deg/s),
//     ADC word length 16 bits).
// Note that 16.4 LSB/dps is itself a rounded figure (2^15 / 2000 = 16.384):
// the largest unclipped rate is 32767 / 16.4 = 1997.99 deg/s, so a rate of
// exactly 2000 deg/s about a sensor axis clips.
//
// Sampling convention (shared with sora/sim/motion.hpp): sample k is the
// instantaneous body rate at t_k = k * dt, quantised, and is held over the
// next interval [t_k, t_k + dt) -- exactly what SoraIntegrator::update(rate,
// dt) assumes. No filtering, bias, noise or scale error is modelled: the
// quantiser only rounds and saturates, so any difference between integrators
// fed the same counts is theirs.
//
// Rounding: to nearest, ties away from zero (0.5 -> 1, -0.5 -> -1), computed
// exactly (no "x + 0.5" double rounding). Heap-free, no I/O, constexpr.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "sora/scalar.hpp"
#include "sora/status.hpp"
#include "sora/vec3.hpp"

namespace sora::sim {

/// One raw gyro sample: x, y, z output registers, in LSB (counts).
/// counts.data() is the `const int16_t raw[3]` a raw-count integrator takes.
using RawCounts = std::array<std::int16_t, 3>;

inline constexpr std::int16_t counts_min = -32768;
inline constexpr std::int16_t counts_max = 32767;

/// +-2000 deg/s sensitivity of ICM-42688-P (GYRO_FS_SEL = 0) and MPU-6500 /
/// MPU-6000 (FS_SEL = 3): see the file comment for the datasheet sections.
inline constexpr double fs2000_sensitivity_lsb_per_dps = 16.4;

/// Rounds value_lsb to the nearest count (ties away from zero) and saturates.
/// Returns ok; data_loss if the rounded value is outside [-32768, 32767] (the
/// output is then the saturated end: every value >= 32767.5 gives 32767, every
/// value < -32768.5 or equal to it gives -32768; +-inf saturates the same way);
/// invalid_argument for NaN (output 0).
[[nodiscard]] constexpr Status round_to_counts(double value_lsb, std::int16_t& counts) {
  if (value_lsb != value_lsb) {
    counts = 0;
    return Status::invalid_argument;
  }
  if (value_lsb >= 32767.5) {
    counts = counts_max;
    return Status::data_loss;
  }
  if (value_lsb <= -32768.5) {
    counts = counts_min;
    return Status::data_loss;
  }
  // |value| < 32768.5 here, so the truncation is defined, and value - whole
  // is exact: it is value's own fractional bits (no new bits are needed).
  auto whole = static_cast<std::int32_t>(value_lsb);  // toward zero
  const double frac = value_lsb - static_cast<double>(whole);
  if (frac >= 0.5) ++whole;
  if (frac <= -0.5) --whole;
  counts = static_cast<std::int16_t>(whole);
  return Status::ok;
}

/// A 16-bit gyro at one full-scale setting.
class GyroQuantizer {
 public:
  /// Precondition: sensitivity_lsb_per_dps > 0 and finite (quantize() returns
  /// failed_precondition otherwise).
  explicit constexpr GyroQuantizer(double sensitivity_lsb_per_dps = fs2000_sensitivity_lsb_per_dps)
      : sensitivity_lsb_per_dps_(sensitivity_lsb_per_dps),
        lsb_per_rad_s_(sensitivity_lsb_per_dps * (180.0 / Constants<double>::pi)),
        rad_s_per_lsb_((Constants<double>::pi / 180.0) / sensitivity_lsb_per_dps) {}

  constexpr double sensitivity_lsb_per_dps() const { return sensitivity_lsb_per_dps_; }
  /// Counts per rad/s (16.4 * 180/pi = 939.6 for the default).
  constexpr double lsb_per_rad_s() const { return lsb_per_rad_s_; }
  /// rad/s per count (the dequantisation scale, 1.0642e-3 for the default).
  constexpr double rad_s_per_lsb() const { return rad_s_per_lsb_; }
  /// Largest rate (rad/s) on one axis that does not clip: 32767.5 LSB.
  constexpr double max_unclipped_rate_rad_s() const { return 32767.5 * rad_s_per_lsb_; }

  /// Quantises a body rate (rad/s) to counts, axis by axis (round_to_counts).
  /// Every axis of `counts` is written. Returns ok; data_loss if any axis
  /// clipped (saturated values written); invalid_argument if any axis is NaN
  /// (that axis reads 0), which takes precedence over data_loss;
  /// failed_precondition for an invalid sensitivity (all axes 0).
  [[nodiscard]] constexpr Status quantize(const Vec3<double>& rate_rad_s, RawCounts& counts) const {
    if (!(lsb_per_rad_s_ > 0.0) || !is_finite(lsb_per_rad_s_)) {
      counts = {0, 0, 0};
      return Status::failed_precondition;
    }
    bool nan_seen = false;
    bool clipped = false;
    for (int axis = 0; axis < 3; ++axis) {
      const Status s = round_to_counts(rate_rad_s[axis] * lsb_per_rad_s_,
                                       counts[static_cast<std::size_t>(axis)]);
      nan_seen = nan_seen || s == Status::invalid_argument;
      clipped = clipped || s == Status::data_loss;
    }
    if (nan_seen) return Status::invalid_argument;
    return clipped ? Status::data_loss : Status::ok;
  }

  /// Counts back to rad/s in scalar type T: T(count) * T(rad_s_per_lsb()).
  /// The count converts exactly; the one rounding is that of the scale to T
  /// and of the product, as firmware holding the scale in T would do.
  template <typename T>
  constexpr Vec3<T> rate_rad_s(const RawCounts& counts) const {
    const T scale = static_cast<T>(rad_s_per_lsb_);
    return {static_cast<T>(counts[0]) * scale, static_cast<T>(counts[1]) * scale,
            static_cast<T>(counts[2]) * scale};
  }

 private:
  double sensitivity_lsb_per_dps_;
  double lsb_per_rad_s_;
  double rad_s_per_lsb_;
};

}  // namespace sora::sim
