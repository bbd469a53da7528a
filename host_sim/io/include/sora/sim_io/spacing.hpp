// SPDX-License-Identifier: MIT
// sora::sim_io — the spacing of a recording's timestamps: min, median, max,
// in memory that does not grow with the trace.
//
// The median is what "a gap" and "a plausible unit" are judged against
// (sora-sim run): a recording's own sample period, robust to the few long
// steps (gaps, dropped samples) and short ones (jitter) that min and max
// pick up. Spacings are counted in buckets of the top 12 mantissa bits of
// their double (relative width 2^-12); each bucket keeps its own min and
// max, so the median is exact whenever the median bucket holds one value
// (every constant-rate recording) and otherwise within half a bucket,
// 1.3e-4 relative. The buckets live in a map, and a run of spacings in the
// same bucket costs one comparison each.
#pragma once

#include <cstdint>
#include <map>

namespace sora::sim_io {

class SpacingStats {
 public:
  /// Adds one step between consecutive samples (s, finite, > 0; anything
  /// else is ignored: the reader rejects such steps before they get here).
  void add(double dt_s);

  std::uint64_t count() const { return count_; }
  /// Smallest / largest step (s); 0 before the first.
  double min_s() const { return count_ == 0 ? 0.0 : min_; }
  double max_s() const { return count_ == 0 ? 0.0 : max_; }
  /// The lower median step (s): the ((count - 1) / 2)-th smallest, exact or
  /// within 1.3e-4 relative (see above); 0 before the first.
  double median_s() const;

 private:
  struct Bucket {
    std::uint64_t count = 0;
    double min = 0.0;
    double max = 0.0;
  };
  std::map<std::uint64_t, Bucket> buckets_;
  std::uint64_t last_key_ = 0;
  Bucket* last_ = nullptr;
  std::uint64_t count_ = 0;
  double min_ = 0.0;
  double max_ = 0.0;
};

}  // namespace sora::sim_io
