// SPDX-License-Identifier: MIT
// sora::sim_io — orientation error metrics for replayed traces.
//
// Error angle: the angle of the rotation q_est (x) q_truth*, in [0, pi]. It
// is the same for q and -q on either side (the |w| below), so a truth whose
// sign flips across a tracking gap needs no special care.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sora/sim/accuracy.hpp"
#include "sora/sim_io/trace.hpp"

namespace sora::sim_io {

/// Angle (rad, [0, pi]) of q_est (x) q_truth*; both need not be unit.
/// Computed as 2 atan2(|vec(d)|, |w(d)|) so that small angles keep their
/// relative precision (2 acos(|w|) would lose half the digits).
/// Inline: the replay calls it three times per sample, and inlined the
/// three sqrt/division chains overlap.
inline double error_angle_rad(const Quatd& q_est, const Quatd& q_truth) {
  const Quatd d = q_est * conjugate(q_truth);
  const double v = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
  const double w = std::fabs(d.w);
  // The replay computes this several times per sample, and atan2 was a
  // measurable share of it. For the small errors it mostly sees, atan(t),
  // t = v / w <= 1/32, by its Taylor series t - t^3/3 + ... - t^11/11: the
  // first omitted term is below t * 2^-60 / 13, far under one ulp.
  if (v <= w * (1.0 / 32.0)) {
    const double t = v / w;
    const double t2 = t * t;
    const double series =
        1.0 - t2 * (1.0 / 3 - t2 * (1.0 / 5 - t2 * (1.0 / 7 - t2 * (1.0 / 9 - t2 * (1.0 / 11)))));
    return 2.0 * t * series;
  }
  return 2.0 * std::atan2(v, w);
}

/// The error at one checkpoint of ErrorTrack.
struct Checkpoint {
  double t_s = 0.0;
  double error_rad = 0.0;
};

/// Final / max / RMS error angle over a run, the time of the max, and the
/// error every `every_s` seconds (the first comparison at or after each
/// multiple of every_s since start_s; every_s <= 0: none). Memory grows only
/// with the number of checkpoints.
class ErrorTrack {
 public:
  ErrorTrack() : ErrorTrack(0.0, 0.0) {}
  ErrorTrack(double every_s, double start_s)
      : every_s_(every_s), start_s_(start_s), next_checkpoint_s_(start_s) {}

  void add(double t_s, double error_rad);

  const sim::ErrorStats& stats() const { return stats_; }
  std::uint64_t count() const { return stats_.count; }
  double final_rad() const { return stats_.final_rad; }
  double max_rad() const { return stats_.max_rad; }
  double rms_rad() const { return stats_.rms_rad(); }
  double final_t_s() const { return final_t_s_; }
  double max_t_s() const { return max_t_s_; }
  const std::vector<Checkpoint>& checkpoints() const { return checkpoints_; }
  /// Errors that were NaN (a lane gone non-finite), and the time of the first.
  std::uint64_t nan_count() const { return nan_count_; }
  double first_nan_t_s() const { return first_nan_t_s_; }

  /// Checkpoints kept at most (memory bound for a tiny every_s); later ones
  /// are dropped and counted.
  static constexpr std::size_t max_checkpoints = 100'000;
  std::uint64_t dropped_checkpoints() const { return dropped_checkpoints_; }

 private:
  sim::ErrorStats stats_;
  std::uint64_t nan_count_ = 0;
  double first_nan_t_s_ = 0.0;
  std::uint64_t dropped_checkpoints_ = 0;
  double final_t_s_ = 0.0;
  double max_t_s_ = 0.0;
  double every_s_;
  double start_s_;
  double next_checkpoint_s_;
  std::vector<Checkpoint> checkpoints_;
};

/// Gyro bias from an opening rest period: the mean rate of the samples with
/// t_s < rest_s (t_s since the trace's start). Also the RMS deviation from
/// that mean, to show whether the "rest" was one.
class RestBiasEstimator {
 public:
  explicit RestBiasEstimator(double rest_s) : rest_s_(rest_s) {}

  /// Adds a sample; returns false (and ignores it) once t_s >= rest_s.
  bool add(double t_s, const Vec3d& rate_rad_s);

  std::uint64_t count() const { return count_; }
  /// Mean rate (rad/s); zero before the first sample.
  Vec3d bias_rad_s() const;
  /// RMS of |rate - mean| over the period (rad/s).
  double rms_deviation_rad_s() const;
  /// RMS of |rate| over the period (rad/s): mean and deviation together.
  double rms_rate_rad_s() const;
  /// Time of the last sample added (s).
  double last_t_s() const { return last_t_s_; }

 private:
  double rest_s_;
  std::uint64_t count_ = 0;
  double last_t_s_ = 0.0;
  Vec3d sum_{};
  Vec3d sum_sq_{};
};

}  // namespace sora::sim_io
