// SPDX-License-Identifier: MIT
// sora::sim::chip — the virtual clock every mocked chip runs on.
//
// Nothing in the simulator reads the host's clock: time moves only when the
// harness advances it or when the firmware waits through a port::Delay.
// Chip models read the clock at the start of every bus transaction and
// produce the samples (and reset-done flags, FIFO words) that are due by
// then, so a driver sees exactly what it would see on hardware at that
// instant. Heap-free, no I/O: compiles for the target too.
#pragma once

#include <cstdint>

#include "sora/port/bus.hpp"

namespace sora::sim::chip {

/// Monotonic virtual time in nanoseconds since the simulation began.
class VirtualClock {
 public:
  std::uint64_t now_ns() const { return now_ns_; }
  /// Moves time forward by dt_ns (saturating at the end of uint64 time).
  void advance_ns(std::uint64_t dt_ns) {
    now_ns_ = dt_ns > UINT64_MAX - now_ns_ ? UINT64_MAX : now_ns_ + dt_ns;
  }
  /// Moves time to t_ns; a t_ns in the past leaves it unchanged (time never
  /// runs backwards).
  void advance_to_ns(std::uint64_t t_ns) {
    if (t_ns > now_ns_) now_ns_ = t_ns;
  }

 private:
  std::uint64_t now_ns_ = 0;
};

/// The port::Delay a driver gets in simulation: a wait advances the virtual
/// clock by exactly the time asked for, and returns at once.
class VirtualDelay final : public port::Delay {
 public:
  explicit VirtualDelay(VirtualClock& clock) : clock_(clock) {}
  std::uint64_t total_us() const { return total_us_; }

 private:
  void do_delay_us(std::uint32_t microseconds) override {
    clock_.advance_ns(static_cast<std::uint64_t>(microseconds) * 1000u);
    total_us_ += microseconds;
  }

  VirtualClock& clock_;
  std::uint64_t total_us_ = 0;
};

}  // namespace sora::sim::chip
