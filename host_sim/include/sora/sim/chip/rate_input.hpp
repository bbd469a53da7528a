// SPDX-License-Identifier: MIT
// sora::sim::chip — the physical input of a mocked gyro: the body rate it
// senses, in rad/s, in the sensor's own axes, as a function of virtual time.
//
// A chip model asks for the rate at each of its own output-data-rate ticks
// (never twice for the same tick, and at non-decreasing times), so an input
// may stream: a trace interpolated on the fly, a motion generator evaluated
// in closed form, or a value the harness holds.
#pragma once

#include <cstdint>

#include "sora/vec3.hpp"

namespace sora::sim {
using Vec3d = Vec3<double>;  // as in sora/sim/motion.hpp
}  // namespace sora::sim

namespace sora::sim::chip {

class RateInput {
 public:
  /// Body rate at virtual time t_ns, rad/s. Should be finite: a non-finite
  /// rate is quantised as a rail (+-inf) or 0 counts (NaN) and counted by
  /// the model as a bad input sample.
  virtual Vec3d rate_rad_s(std::uint64_t t_ns) = 0;

 protected:
  ~RateInput() = default;
};

/// The rate the harness last set, whatever the time (a sample-and-hold).
class HeldRate final : public RateInput {
 public:
  void set(const Vec3d& rate_rad_s) { rate_ = rate_rad_s; }
  const Vec3d& value() const { return rate_; }
  Vec3d rate_rad_s(std::uint64_t /*t_ns*/) override { return rate_; }

 private:
  Vec3d rate_{};
};

/// Any motion with a `Vec3d rate_at(double t_s) const` (sora::sim::Scenario
/// segments, ConstantRate, Coning, SmoothRandom), evaluated at t_ns * 1e-9 s.
template <typename Motion>
class MotionRate final : public RateInput {
 public:
  explicit MotionRate(const Motion& motion) : motion_(motion) {}
  Vec3d rate_rad_s(std::uint64_t t_ns) override {
    return motion_.rate_at(static_cast<double>(t_ns) * 1e-9);
  }

 private:
  const Motion& motion_;
};

}  // namespace sora::sim::chip
