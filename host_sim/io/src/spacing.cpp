// SPDX-License-Identifier: MIT
#include "sora/sim_io/spacing.hpp"

#include <cmath>
#include <cstring>

namespace sora::sim_io {

void SpacingStats::add(double dt_s) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) return;
  // For positive doubles the bit pattern orders like the value: the top
  // 1 + 11 + 12 bits are a monotone bucket index.
  std::uint64_t bits = 0;
  std::memcpy(&bits, &dt_s, sizeof bits);
  const std::uint64_t key = bits >> 40;
  if (last_ == nullptr || key != last_key_) {
    Bucket& b = buckets_[key];
    if (b.count == 0) b.min = b.max = dt_s;
    last_ = &b;  // map nodes never move
    last_key_ = key;
  }
  ++last_->count;
  if (dt_s < last_->min) last_->min = dt_s;
  if (dt_s > last_->max) last_->max = dt_s;
  if (count_ == 0 || dt_s < min_) min_ = dt_s;
  if (count_ == 0 || dt_s > max_) max_ = dt_s;
  ++count_;
}

double SpacingStats::median_s() const {
  if (count_ == 0) return 0.0;
  const std::uint64_t index = (count_ - 1) / 2;  // 0-based rank of the lower median
  std::uint64_t seen = 0;
  for (const auto& [key, b] : buckets_) {
    (void)key;
    if (index < seen + b.count) return b.min == b.max ? b.min : 0.5 * (b.min + b.max);
    seen += b.count;
  }
  return max_;  // not reached: the counts add up to count_
}

}  // namespace sora::sim_io
