// SPDX-License-Identifier: MIT
// examples/common — the start-up sequence every example runs: probe the
// chip, reset it, configure it, start the pipeline; on failure, say which
// step failed and with what status (the firmware then stops; yours might
// retry, or run without the gyro).
#pragma once

#include "console.h"
#include "sora/status.hpp"

namespace example {

inline bool step_ok(const char* step, sora::Status s) {
  if (s == sora::Status::ok) return true;
  console_write("bring-up failed at ");
  console_write(step);
  console_write(": ");
  console_write(sora::to_string(s));
  console_write("\n");
  return false;
}

/// probe(), reset(), configure(config), pipeline.start(): true when all ok.
template <typename Driver, typename Config, typename Pipeline>
bool bring_up(Driver& driver, const Config& config, Pipeline& pipeline) {
  const auto probe = driver.probe();
  if (!step_ok("probe", probe.status)) {
    console_write("  identity register: expected ");
    console_write_i32(probe.expected);
    console_write(", found ");
    console_write_i32(probe.found);
    console_write("\n");
    return false;
  }
  return step_ok("reset", driver.reset()) && step_ok("configure", driver.configure(config)) &&
         step_ok("start", pipeline.start());
}

}  // namespace example
