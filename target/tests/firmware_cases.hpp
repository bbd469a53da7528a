// SPDX-License-Identifier: MIT
// sora target tests — the whole-firmware-path cases, shared by the target
// image (firmware_path.cpp) and the host generator of their expected bits
// (gen_firmware_reference.cpp), so both run exactly the same inputs.
#pragma once

#include <cstdint>

#include "sora/sim/chip/firmware_run.hpp"
#include "sora/sim/motion.hpp"

namespace sora_target {

struct FirmwareCase {
  const char* name;
  std::uint64_t seed;  ///< make_varied_scenario seed
  std::uint32_t samples;
  std::uint32_t poll_period_us;
  double noise_dps;  ///< chip white noise
};

// 1: a main loop draining the FIFO every 4 ms (4 packets per poll).
// 2: polled every 300 ms: the 2 KiB FIFO (256 packets of 8 bytes) overflows
//    between polls, so packets are lost and must be counted identically;
//    with chip noise, so the noise generator must also agree bit for bit.
inline constexpr FirmwareCase firmware_cases[] = {
    {"fifo every 4 ms", 0x50A4'2024'0001ULL, 3000, 4000, 0.0},
    {"fifo every 300 ms, overflowing, noisy", 0x50A4'2024'0002ULL, 3000, 300000, 0.5},
};
inline constexpr int firmware_case_count = 2;

inline sora::sim::chip::FirmwareRunResult run_firmware_case(const FirmwareCase& c) {
  sora::sim::Scenario scenario;
  sora::sim::chip::FirmwareRunResult failed;
  if (sora::sim::make_varied_scenario(c.seed, scenario) != sora::Status::ok) {
    failed.status = sora::Status::failed_precondition;
    failed.step = "scenario";
    return failed;
  }
  sora::sim::chip::FirmwareRunConfig config;
  config.samples = c.samples;
  config.poll_period_us = c.poll_period_us;
  config.imperfections.noise_rad_s = c.noise_dps * (3.14159265358979323846 / 180.0);
  config.imperfections.noise_seed = c.seed;
  return sora::sim::chip::run_icm42688_fifo_firmware(scenario, config);
}

}  // namespace sora_target
