// SPDX-License-Identifier: MIT
// Bare-metal example, Cortex-M4F: an ICM-42688-P on SPI, its FIFO drained
// by sora::port::GyroPipeline into sora::SoraIntegrator<float> (the M4F's
// single-precision FPU), either from the main loop (default) or from the
// gyro's data-ready interrupt (EXAMPLE_DRAIN_IN_ISR=1).
//
// With EXAMPLE_SIMULATED_GYRO (the QEMU demo, mps2-an386) the chip is the
// simulator's model, fed a scripted rotation (common/demo_motion.h); the
// image checks its final attitude and exits 0 (match) or 1 via semihosting.
#include <cstdint>

#include "board.h"
#include "bring_up.hpp"
#include "console.h"
#include "demo_motion.h"
#include "sora/integrator.hpp"
#include "sora/port/c_platform.hpp"
#include "sora/port/drivers/icm42688.hpp"
#include "sora/port/pipeline.hpp"

#ifndef EXAMPLE_DRAIN_IN_ISR
#define EXAMPLE_DRAIN_IN_ISR 0
#endif

namespace {

using Integrator = sora::SoraIntegrator<float>;
using Pipeline = sora::port::GyroPipeline<sora::port::Icm42688, Integrator>;

// The chain from your SPI function to the attitude. All of it is touched
// by one context at a time: the main loop during bring-up, then either the
// main loop (polling) or only the interrupt handler (EXAMPLE_DRAIN_IN_ISR).
sora::port::CSpiDevice g_spi(sora_port_spi{nullptr, board_gyro_spi_transact});
sora::port::CDelay g_delay(sora_port_delay{nullptr, board_delay_us});
sora::port::SpiRegisterBus g_bus(g_spi);  // ICM-42688-P: bit 7 = read (DS-000347 §9)
sora::port::Icm42688 g_gyro(g_bus, g_delay);
Integrator g_attitude;
Pipeline g_pipeline(g_gyro, g_attitude);

// Written by the interrupt handler, read by the main loop: volatile. Each
// is one aligned word, so a read is atomic; anything wider (the attitude,
// the counters) is copied with interrupts masked.
volatile std::uint32_t g_bad_polls = 0;
volatile std::uint8_t g_last_bad_status = 0;

void drain() {
  const sora::Status s = g_pipeline.poll();
  if (s != sora::Status::ok) {
    g_bad_polls = g_bad_polls + 1u;
    g_last_bad_status = static_cast<std::uint8_t>(s);
  }
}

// FIFO watermark / data-ready interrupt (INT1 -> Gyro_IRQHandler -> here).
void on_gyro_interrupt() {
  drain();
}

struct Snapshot {
  sora::Quat<float> q;
  sora::port::PipelineCounters counters;
};

Snapshot snapshot() {
  if (EXAMPLE_DRAIN_IN_ISR) board_irq_disable();
  const Snapshot s{g_attitude.orientation(), g_pipeline.counters()};
  if (EXAMPLE_DRAIN_IN_ISR) board_irq_enable();
  return s;
}

void write_millionths(float v) {
  const float scaled = v * 1e6f;
  console_write_i32(static_cast<std::int32_t>(scaled < 0.0f ? scaled - 0.5f : scaled + 0.5f));
}

}  // namespace

int main() {
  board_init();
  console_write(EXAMPLE_DRAIN_IN_ISR
                    ? "sora bare-metal-m4f: ICM-42688-P -> SPI -> FIFO drained in the data-ready "
                      "interrupt -> SoraIntegrator<float>\n"
                    : "sora bare-metal-m4f: ICM-42688-P -> SPI -> FIFO drained in the main loop "
                      "-> SoraIntegrator<float>\n");
  const sora::port::Icm42688Config config{};  // +-2000 deg/s, 1 kHz, FIFO
  if (!example::bring_up(g_gyro, config, g_pipeline)) console_exit(0);

  const std::int16_t counts[3] = DEMO_COUNTS_INIT;
  board_sim_start_motion(counts, DEMO_LSB_PER_DPS, DEMO_SAMPLES);

  if (EXAMPLE_DRAIN_IN_ISR && board_enable_gyro_interrupt(on_gyro_interrupt) != 0) {
    console_write("no gyro interrupt on this board\n");
    console_exit(0);
  }
  // The firmware's loop. A real one never ends; the demo stops once the
  // scripted motion is over and the FIFO has been drained.
  std::uint32_t last_poll_ms = board_millis();
#if EXAMPLE_SIMULATED_GYRO
  std::uint32_t done_at_ms = 0;
  bool motion_done = false;
#endif
  for (;;) {
    board_wait_for_interrupt();  // SysTick (1 ms), or the gyro's interrupt
    const std::uint32_t now = board_millis();
    if (!EXAMPLE_DRAIN_IN_ISR && now - last_poll_ms >= 4u) {  // 4 FIFO packets at 1 kHz
      last_poll_ms = now;
      drain();
    }
#if EXAMPLE_SIMULATED_GYRO
    if (!motion_done && board_sim_motion_left() == 0) {
      motion_done = true;
      done_at_ms = now;
    }
    if (motion_done && now - done_at_ms >= DEMO_SETTLE_MS) break;
#endif
  }

  // The demo's check: the attitude against the closed-form rotation.
  const Snapshot s = snapshot();
  const sora::Quat<float> want{static_cast<float>(DEMO_Q_W), static_cast<float>(DEMO_Q_X),
                               static_cast<float>(DEMO_Q_Y), static_cast<float>(DEMO_Q_Z)};
  // Error rotation want* (x) q: its vector part is sin(err/2) * axis, so
  // err^2 ~= 4 |v|^2 for a small error (no sqrt needed).
  const sora::Quat<float> d = conjugate(want) * s.q;
  const float err_sq = 4.0f * (d.x * d.x + d.y * d.y + d.z * d.z);
  const bool attitude_ok = err_sq <= DEMO_FLOAT_TOL_RAD * DEMO_FLOAT_TOL_RAD;
  const bool counts_ok = s.counters.integrated >= DEMO_SAMPLES && s.counters.lost == 0 &&
                         s.counters.skipped == 0 && g_bad_polls == 0;

  console_write("attitude q (millionths) = ");
  write_millionths(s.q.w);
  console_write(" ");
  write_millionths(s.q.x);
  console_write(" ");
  write_millionths(s.q.y);
  console_write(" ");
  write_millionths(s.q.z);
  console_write("\nexpected q (millionths) = 947164 85724 -171448 257172 (tolerance 4.4e-5 rad)\n");
  console_write("samples integrated ");
  console_write_i32(static_cast<std::int32_t>(s.counters.integrated));
  console_write(", lost ");
  console_write_i32(static_cast<std::int32_t>(s.counters.lost));
  console_write(", skipped ");
  console_write_i32(static_cast<std::int32_t>(s.counters.skipped));
  console_write(", failed polls ");
  console_write_i32(static_cast<std::int32_t>(g_bad_polls));
  if (g_bad_polls != 0) {
    console_write(" (last: ");
    console_write(sora::to_string(static_cast<sora::Status>(g_last_bad_status)));
    console_write(")");
  }
  console_write("\n");
  console_write(attitude_ok && counts_ok ? "PASS: attitude within tolerance\n"
                                         : "FAIL: attitude or counters off\n");
  console_exit(attitude_ok && counts_ok);
}
