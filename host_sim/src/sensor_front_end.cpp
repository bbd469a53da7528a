// SPDX-License-Identifier: MIT
// sora::sim::chip — ODR ticks, imperfections and quantisation.
#include "sora/sim/chip/sensor_front_end.hpp"

namespace sora::sim::chip {
namespace {
constexpr double kDegPerRad = 57.295779513082320876798154814105;
}  // namespace

void SensorFrontEnd::start(std::uint64_t now_ns, double sensitivity_lsb_per_dps,
                           std::uint32_t period_ns) {
  on_ = sensitivity_lsb_per_dps > 0.0 && period_ns > 0;
  sensitivity_ = sensitivity_lsb_per_dps;
  period_ns_ = period_ns;
  next_tick_ns_ = now_ns + period_ns;
  history_count_ = 0;
  history_head_ = 0;
}

void SensorFrontEnd::set_imperfections(const Imperfections& imp) {
  imp_ = imp;
  if (imp_.lag_samples > max_lag_samples) imp_.lag_samples = max_lag_samples;
  noise_ = Xoshiro256StarStar(imp_.noise_seed);
  history_count_ = 0;
  history_head_ = 0;
}

bool SensorFrontEnd::next_due(std::uint64_t now_ns, RateInput& input, SensedSample& out) {
  while (on_ && next_tick_ns_ <= now_ns) {
    const std::uint64_t t = next_tick_ns_;
    next_tick_ns_ += period_ns_;
    const Vec3d now_rate = input.rate_rad_s(t);
    Vec3d rate = now_rate;
    if (imp_.lag_samples > 0) {
      // The lag line: history_ holds the last lag + 1 inputs; before it has
      // filled, the oldest input seen stands in (the sensor's first output
      // is its first input, not zero). Skipped without a lag: the replay
      // runs this per sample.
      constexpr std::uint32_t slots = max_lag_samples + 1;
      history_[history_head_] = now_rate;
      history_head_ = (history_head_ + 1) % slots;
      if (history_count_ < slots) ++history_count_;
      std::uint32_t back = imp_.lag_samples;
      if (back >= history_count_) back = history_count_ - 1;
      rate = history_[(history_head_ + slots - 1 - back) % slots];
    }

    if (t >= stall_from_ns_ && t < stall_until_ns_) {
      ++stalled_;
      continue;
    }
    out = {};
    out.t_ns = t;
    const double r[3] = {rate.x, rate.y, rate.z};
    const double bias[3] = {imp_.bias_rad_s.x, imp_.bias_rad_s.y, imp_.bias_rad_s.z};
    const double scale[3] = {imp_.scale_error.x, imp_.scale_error.y, imp_.scale_error.z};
    for (int axis = 0; axis < 3; ++axis) {
      double sensed = (1.0 + scale[axis]) * r[axis] + bias[axis];
      if (imp_.noise_rad_s > 0.0) {
        double sum = 0.0;  // Irwin-Hall: sum of 12 U(0,1) - 6 has mean 0, variance 1
        for (int k = 0; k < 12; ++k) sum += noise_.uniform01();
        sensed += imp_.noise_rad_s * (sum - 6.0);
      }
      std::int16_t c = 0;
      const Status s = round_to_counts(sensed * kDegPerRad * sensitivity_, c);
      if (s == Status::invalid_argument) out.bad_input = true;
      // round_to_counts has already saturated to int16; the chip's rails may be narrower.
      if (c > rail_max_) c = rail_max_;
      if (c < rail_min_) c = rail_min_;
      if (c == rail_max_ || c == rail_min_) out.clipped = true;
      out.counts[static_cast<std::size_t>(axis)] = c;
    }
    ++samples_;
    if (out.clipped) ++clipped_;
    return true;
  }
  return false;
}

}  // namespace sora::sim::chip
