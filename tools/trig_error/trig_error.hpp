// SPDX-License-Identifier: MIT
// sora-trig-error — error of the fixed-point sin/cos against double <cmath>.
//
// Header-only so that the tool (tools/trig_error/main.cpp) and the contract
// test (tests/fixed_trig_test.cpp) run exactly the same measurement: the
// figures in sora/fixed/trig.hpp come from here. Host only (uses <cmath>).
#pragma once

#include <cmath>
#include <cstdint>

#include "sora/fixed/trig.hpp"

namespace sora_tools {

/// Error of one output (sin or cos) over a sweep, in LSB of Q1.31 (2^-31).
struct ErrorStats {
  double max_lsb = 0.0;               ///< max |result - reference|
  double rms_lsb = 0.0;               ///< sqrt(mean of squared error)
  std::uint32_t worst_angle = 0;      ///< input (as given to the function) of the max error
  std::int32_t worst_raw = 0;         ///< raw result at worst_angle
  double worst_reference = 0.0;       ///< reference value (not scaled) at worst_angle
  std::uint64_t count = 0;            ///< angles measured
  std::uint64_t int32_min_count = 0;  ///< results equal to INT32_MIN (must be 0)
};

struct SinCosErrors {
  ErrorStats sin;
  ErrorStats cos;
};

/// Radians per LSB of a binary angle whose full turn is 2^bits.
inline double rad_per_lsb(int bits) {
  return std::ldexp(2.0 * std::acos(-1.0), -bits);
}

/// |raw * 2^-31 - reference| in LSB of Q1.31.
inline double error_lsb(std::int32_t raw, double reference) {
  return std::fabs(static_cast<double>(raw) - std::ldexp(reference, 31));
}

namespace detail {

class Accumulator {
 public:
  void add(std::uint32_t angle, std::int32_t raw, double reference) {
    const double err = error_lsb(raw, reference);
    sum_sq_ += err * err;
    ++stats_.count;
    if (raw == INT32_MIN) ++stats_.int32_min_count;
    if (err > stats_.max_lsb) {
      stats_.max_lsb = err;
      stats_.worst_angle = angle;
      stats_.worst_raw = raw;
      stats_.worst_reference = reference;
    }
  }
  ErrorStats finish() const {
    ErrorStats s = stats_;
    if (s.count != 0) s.rms_lsb = std::sqrt(sum_sq_ / static_cast<double>(s.count));
    return s;
  }

 private:
  ErrorStats stats_{};
  double sum_sq_ = 0.0;
};

}  // namespace detail

/// sincos_bam32 at the `count` angles first + k * stride (k = 0..count-1,
/// mod 2^32) against std::sin / std::cos of angle * 2 pi / 2^32 in double.
inline SinCosErrors measure_bam32(std::uint32_t first, std::uint32_t stride, std::uint64_t count) {
  detail::Accumulator s;
  detail::Accumulator c;
  const double scale = rad_per_lsb(32);
  std::uint32_t angle = first;
  for (std::uint64_t k = 0; k < count; ++k, angle += stride) {
    const sora::SinCosQ31 r = sora::sincos_bam32(angle);
    const double rad = static_cast<double>(angle) * scale;
    s.add(angle, r.sin.raw(), std::sin(rad));
    c.add(angle, r.cos.raw(), std::cos(rad));
  }
  return {s.finish(), c.finish()};
}

/// sincos_bam16 at all 65536 inputs, as above with a full turn of 2^16.
inline SinCosErrors measure_bam16() {
  detail::Accumulator s;
  detail::Accumulator c;
  const double scale = rad_per_lsb(16);
  for (std::uint32_t a = 0; a <= 0xFFFFu; ++a) {
    const auto angle = static_cast<std::uint16_t>(a);
    const sora::SinCosQ31 r = sora::sincos_bam16(angle);
    const double rad = static_cast<double>(angle) * scale;
    s.add(angle, r.sin.raw(), std::sin(rad));
    c.add(angle, r.cos.raw(), std::cos(rad));
  }
  return {s.finish(), c.finish()};
}

}  // namespace sora_tools
