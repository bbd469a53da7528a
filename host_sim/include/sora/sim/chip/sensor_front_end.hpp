// SPDX-License-Identifier: MIT
// sora::sim::chip — the sensing part every mocked gyro shares: an output
// data rate on the virtual clock, the physical rate sampled at each tick,
// optional imperfections, quantisation to 16-bit counts at the configured
// full scale with saturation at the rails.
//
// Output model, per tick n at t_n = t_on + n * period (n = 1, 2, ...: the
// first sample lands one period after the sensor is switched on):
//   rate_n   = input(t_{n - lag})                     (lag in whole ODR periods)
//   sensed_n = (1 + scale_error) * rate_n + bias + noise_n      (per axis)
//   counts_n = round(sensed_n [deg/s] * sensitivity), saturated to
//              [rail_min, rail_max]
// Rounding is sora::sim::round_to_counts (to nearest, ties away from zero,
// exact). Noise is zero-mean with the given standard deviation per axis,
// from the sum of 12 uniform draws of sora::sim::Xoshiro256StarStar (the
// Irwin-Hall approximation of a Gaussian, bounded at 6 sigma): no libm, so a
// seeded run is bit-identical on the host and on a target.
// Heap-free, no I/O.
#pragma once

#include <cstddef>
#include <cstdint>

#include "sora/sim/chip/rate_input.hpp"
#include "sora/sim/prng.hpp"
#include "sora/sim/quantize.hpp"
#include "sora/vec3.hpp"

namespace sora::sim::chip {

/// Optional sensor imperfections (all zero: an ideal quantising gyro).
struct Imperfections {
  Vec3d bias_rad_s{};             ///< added to every sample
  Vec3d scale_error{};            ///< relative: sensed = (1 + e) * rate
  double noise_rad_s = 0.0;       ///< white noise, standard deviation per axis per sample
  std::uint32_t lag_samples = 0;  ///< output delayed by this many ODR periods (<= max_lag_samples)
  std::uint64_t noise_seed = 1;
};

/// One generated sample.
struct SensedSample {
  RawCounts counts{};
  std::uint64_t t_ns = 0;  ///< the tick it was sampled at
  bool clipped = false;    ///< an axis saturated at a rail
  bool bad_input = false;  ///< the input rate was NaN on an axis (that axis reads 0)
};

class SensorFrontEnd {
 public:
  static constexpr std::uint32_t max_lag_samples = 64;

  /// Rails of the output word; most chips use the full int16 range.
  SensorFrontEnd(std::int16_t rail_min = counts_min, std::int16_t rail_max = counts_max)
      : rail_min_(rail_min), rail_max_(rail_max) {}

  /// Starts (or restarts) ticking: the first tick is at now_ns + period_ns.
  /// sensitivity must be > 0 and period > 0, else the sensor stays off.
  void start(std::uint64_t now_ns, double sensitivity_lsb_per_dps, std::uint32_t period_ns);
  /// Changes the full scale without moving the tick grid.
  void set_sensitivity(double sensitivity_lsb_per_dps) { sensitivity_ = sensitivity_lsb_per_dps; }
  /// Stops ticking (power down, reset).
  void stop() { on_ = false; }
  bool running() const { return on_; }
  std::uint32_t period_ns() const { return period_ns_; }
  /// Time of the next tick (meaningful while running()).
  std::uint64_t next_tick_ns() const { return next_tick_ns_; }

  /// Takes effect from the next tick; lag_samples is clamped to max_lag_samples.
  void set_imperfections(const Imperfections& imp);
  const Imperfections& imperfections() const { return imp_; }

  /// Ticks in [from_ns, until_ns) produce no sample (a stalled data path:
  /// the chip's data-ready never rises there). One window at a time.
  void stall(std::uint64_t from_ns, std::uint64_t until_ns) {
    stall_from_ns_ = from_ns;
    stall_until_ns_ = until_ns;
  }

  /// If a tick is due by now_ns, samples it into out and returns true (call
  /// again for the next one: several may be due). Stalled ticks are consumed
  /// without a sample. Returns false when none is due or the sensor is off.
  bool next_due(std::uint64_t now_ns, RateInput& input, SensedSample& out);

  std::uint64_t samples() const { return samples_; }
  std::uint64_t clipped_samples() const { return clipped_; }
  std::uint64_t stalled_ticks() const { return stalled_; }

 private:
  std::int16_t rail_min_;
  std::int16_t rail_max_;
  bool on_ = false;
  double sensitivity_ = 0.0;
  std::uint32_t period_ns_ = 0;
  std::uint64_t next_tick_ns_ = 0;
  Imperfections imp_{};
  Xoshiro256StarStar noise_{1};
  Vec3d history_[max_lag_samples + 1] = {};
  std::uint32_t history_count_ = 0;
  std::uint32_t history_head_ = 0;
  std::uint64_t stall_from_ns_ = 0;
  std::uint64_t stall_until_ns_ = 0;
  std::uint64_t samples_ = 0;
  std::uint64_t clipped_ = 0;
  std::uint64_t stalled_ = 0;
};

}  // namespace sora::sim::chip
