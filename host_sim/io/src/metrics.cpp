// SPDX-License-Identifier: MIT
#include "sora/sim_io/metrics.hpp"

#include <cmath>

namespace sora::sim_io {

void ErrorTrack::add(double t_s, double error_rad) {
  stats_.add(error_rad);
  final_t_s_ = t_s;
  if (stats_.max_rad == error_rad || std::isnan(error_rad)) max_t_s_ = t_s;
  if (every_s_ > 0.0 && t_s >= next_checkpoint_s_) {
    checkpoints_.push_back({t_s, error_rad});
    // Next multiple of every_s strictly after t_s, counted from the start
    // (by index, not by accumulating every_s).
    const double start = next_checkpoint_s_ - static_cast<double>(checkpoint_index_) * every_s_;
    while (next_checkpoint_s_ <= t_s) {
      ++checkpoint_index_;
      next_checkpoint_s_ = start + static_cast<double>(checkpoint_index_) * every_s_;
    }
  }
}

bool RestBiasEstimator::add(double t_s, const Vec3d& rate_rad_s) {
  if (!(t_s < rest_s_)) return false;
  ++count_;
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
