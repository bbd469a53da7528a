// SPDX-License-Identifier: MIT
// sora::sim::chip — the whole firmware path in one heap-free function, so
// the host and an emulated Cortex-M4F run the very same code and must end on
// the same bits:
//
//   sim::Scenario (motion, exact)                          the physical world
//     -> Icm42688Model: ODR ticks on a virtual clock,     the chip
//        quantisation, FIFO packets
//     -> port::SpiRegisterBus                              the firmware's bus
//     -> port::Icm42688: probe, reset, configure, FIFO     the firmware's driver
//     -> port::GyroPipeline                                the firmware's glue
//     -> SoraIntegratorFixed (Q2.30)                       the integrator
//
// The firmware polls every poll_period_us (as a main loop draining the FIFO
// would), so each poll finds several packets. The scenario is sampled at the
// chip's ticks: tick n (n = 0, 1, ...) reads the scenario's sample n at
// t = n * ODR period (sora::sim::MotionStream). Deterministic: no host
// clock, no libm, no heap (the scenario math is sora's own, with
// -ffp-contract=off, see sora/sim/motion.hpp).
#pragma once

#include <cstdint>

#include "sora/port/pipeline.hpp"
#include "sora/sim/chip/sensor_front_end.hpp"
#include "sora/sim/motion.hpp"
#include "sora/status.hpp"

namespace sora::sim::chip {

struct FirmwareRunConfig {
  std::uint32_t samples = 2000;         ///< chip samples to integrate (1 kHz ODR)
  std::uint32_t poll_period_us = 4000;  ///< firmware drains the FIFO this often
  Imperfections imperfections{};
};

struct FirmwareRunResult {
  /// ok, or the first failing step's status (see `step`).
  Status status = Status::ok;
  /// "probe", "reset", "configure", "start", "poll" or "" when ok.
  const char* step = "";
  std::int32_t q_raw[4] = {};  ///< final quaternion w, x, y, z: Q2.30 raw words
  port::PipelineCounters counters{};
  std::uint64_t chip_samples = 0;  ///< samples the model generated
  std::uint64_t chip_dropped = 0;  ///< lost by the model (FIFO overflow)
  std::uint64_t bus_transactions = 0;
  std::uint32_t polls = 0;
};

/// Runs the chain above for `scenario` (started from its initial attitude)
/// until config.samples chip samples have been integrated or lost.
FirmwareRunResult run_icm42688_fifo_firmware(const Scenario& scenario,
                                             const FirmwareRunConfig& config);

}  // namespace sora::sim::chip
