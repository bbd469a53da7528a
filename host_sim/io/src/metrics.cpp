// SPDX-License-Identifier: MIT
#include "sora/sim_io/metrics.hpp"

#include <cmath>

namespace sora::sim_io {

void ErrorTrack::add(double t_s, double error_rad) {
  stats_.add(error_rad);
  final_t_s_ = t_s;
  if (std::isnan(error_rad) && nan_count_++ == 0) first_nan_t_s_ = t_s;
  if (stats_.max_rad == error_rad || std::isnan(error_rad)) max_t_s_ = t_s;
  if (every_s_ > 0.0 && t_s >= next_checkpoint_s_) {
    if (checkpoints_.size() < max_checkpoints) {
      checkpoints_.push_back({t_s, error_rad});
    } else {
      ++dropped_checkpoints_;
    }
    // Next multiple of every_s strictly after t_s, counted from the start
    // (by index, not by accumulating every_s), found by one division: a
    // loop over the skipped multiples spins for a tiny every_s (1e-300).
    const double k = std::floor((t_s - start_s_) / every_s_) + 1.0;
    // Beyond 2^53 the index has no integer resolution left (every_s far
    // below the step): every later comparison is a checkpoint.
    constexpr double max_index = 9007199254740992.0;
    next_checkpoint_s_ = k <= max_index ? start_s_ + k * every_s_ : t_s;
    // Rounding can leave the product at or below t_s: the next time is then
    // the next representable one, so the checkpoints still advance.
    if (!(next_checkpoint_s_ > t_s)) next_checkpoint_s_ = std::nextafter(t_s, INFINITY);
  }
}

bool RestBiasEstimator::add(double t_s, const Vec3d& rate_rad_s) {
  if (!(t_s < rest_s_)) return false;
  ++count_;
  last_t_s_ = t_s;
  sum_ = sum_ + rate_rad_s;
  for (int a = 0; a < 3; ++a) sum_sq_[a] += rate_rad_s[a] * rate_rad_s[a];
  return true;
}

Vec3d RestBiasEstimator::bias_rad_s() const {
  if (count_ == 0) return {};
  return (1.0 / static_cast<double>(count_)) * sum_;
}

double RestBiasEstimator::rms_deviation_rad_s() const {
  if (count_ == 0) return 0.0;
  const double n = static_cast<double>(count_);
  const Vec3d m = bias_rad_s();
  double var = 0.0;
  for (int a = 0; a < 3; ++a) var += sum_sq_[a] / n - m[a] * m[a];
  return var > 0.0 ? std::sqrt(var) : 0.0;
}

}  // namespace sora::sim_io

namespace sora::sim_io {

double RestBiasEstimator::rms_rate_rad_s() const {
  if (count_ == 0) return 0.0;
  const double ms = (sum_sq_[0] + sum_sq_[1] + sum_sq_[2]) / static_cast<double>(count_);
  return std::sqrt(ms);
}

}  // namespace sora::sim_io
