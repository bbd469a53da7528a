// SPDX-License-Identifier: MIT
/* C example: the same firmware as bare-metal-m0, in C99 through the C API
 * (sora/sora.h, sora/port/sora_pipeline.h), no C++ of your own. An
 * ICM-42688-P on SPI, its FIFO drained from the main loop into the
 * fixed-point integrator. Builds for a PC (board_host_sim.c, virtual time)
 * and for a Cortex-M (board_qemu_sim.c, or your board_template.c).
 *
 * The demo (a simulated chip) ends after the scripted motion of
 * common/demo_motion.h and checks the attitude: exit 0 on a match. */
#include <stdint.h>

#include "board.h"
#include "console.h"
#include "demo_motion.h"
#include "sora/port/sora_pipeline.h"
#include "sora/sora.h"

/* Caller-provided storage: the integrator (48 bytes) and the pipeline
 * handle (512 bytes), static here; nothing is allocated. */
static sora_fixed_integrator_storage g_attitude_storage;
static sora_pipeline_storage g_pipeline_storage;

static int step_ok(const char* step, sora_status s) {
  if (s == SORA_OK) return 1;
  console_write("failed at ");
  console_write(step);
  console_write(": ");
  console_write(sora_status_name(s));
  console_write("\n");
  return 0;
}

int main(void) {
  board_init();
  console_write(
      "sora C example: ICM-42688-P -> SPI -> sora_pipeline (C API) -> fixed integrator\n");

  sora_fixed_integrator* attitude = 0;
  sora_pipeline* pipeline = 0;
  if (!step_ok("integrator", sora_fixed_integrator_create(&g_attitude_storage,
                                                          sizeof g_attitude_storage, &attitude))) {
    console_exit(0);
  }
  sora_pipeline_config config = sora_pipeline_default_config();
  config.chip = SORA_CHIP_ICM42688;
  config.bus = SORA_BUS_SPI;
  config.spi.transact = board_gyro_spi_transact; /* your SPI function */
  config.delay.delay_us = board_delay_us;        /* your delay */
  config.fixed = attitude;                       /* full_scale_dps 0: +-2000 deg/s */
  if (!step_ok("pipeline", sora_pipeline_create(&g_pipeline_storage, sizeof g_pipeline_storage,
                                                &config, &pipeline)) ||
      !step_ok("start", sora_pipeline_start(pipeline, 0))) {
    uint8_t expected = 0, found = 0;
    if (pipeline != 0 && sora_pipeline_identity(pipeline, &expected, &found) == SORA_OK) {
      console_write("  identity register: expected ");
      console_write_i32(expected);
      console_write(", found ");
      console_write_i32(found);
      console_write("\n");
    }
    console_exit(0);
  }

  const int16_t counts[3] = DEMO_COUNTS_INIT;
  board_sim_start_motion(counts, DEMO_LSB_PER_DPS, DEMO_SAMPLES);

  /* The main loop: drain the FIFO every 4 ms (4 packets at 1 kHz). */
  uint32_t last_poll_ms = board_millis();
  uint32_t failed_polls = 0;
#if EXAMPLE_SIMULATED_GYRO
  uint32_t done_at_ms = 0;
  int motion_done = 0;
#endif
  for (;;) {
    board_wait_for_interrupt();
    const uint32_t now = board_millis();
    if (now - last_poll_ms >= 4u) {
      last_poll_ms = now;
      const sora_status s = sora_pipeline_poll(pipeline);
      if (s != SORA_OK) {
        ++failed_polls; /* SORA_DATA_LOSS: counted; SORA_FAILED_PRECONDITION: start again */
        if (s == SORA_FAILED_PRECONDITION) (void)sora_pipeline_start(pipeline, 0);
      }
    }
#if EXAMPLE_SIMULATED_GYRO
    /* The demo ends after the scripted motion; your firmware runs on. */
    if (!motion_done && board_sim_motion_left() == 0) {
      motion_done = 1;
      done_at_ms = now;
    }
    if (motion_done && now - done_at_ms >= DEMO_SETTLE_MS) break;
#endif
  }

  sora_pipeline_counters n;
  int32_t got[4];
  const int32_t want[4] = DEMO_Q30_INIT;
  if (!step_ok("counters", sora_pipeline_get_counters(pipeline, &n)) ||
      !step_ok("orientation", sora_fixed_integrator_orientation_q30(attitude, got))) {
    console_exit(0);
  }
  int attitude_ok = 1;
  for (int i = 0; i < 4; ++i) {
    const int32_t diff = got[i] - want[i];
    if (diff > DEMO_Q30_TOL_LSB || diff < -DEMO_Q30_TOL_LSB) attitude_ok = 0;
  }
  const int counts_ok =
      n.integrated >= DEMO_SAMPLES && n.lost == 0 && n.skipped == 0 && failed_polls == 0;
  console_write("attitude q = ");
  for (int i = 0; i < 4; ++i) {
    console_write_q30(got[i]);
    console_write(i < 3 ? " " : "\n");
  }
  console_write("expected q = ");
  for (int i = 0; i < 4; ++i) {
    console_write_q30(want[i]);
    console_write(i < 3 ? " " : "");
  }
  console_write(" (tolerance 591 LSB of Q2.30 per component: 1.1e-6 rad)\n");
  console_write("samples integrated ");
  console_write_i32((int32_t)n.integrated);
  console_write(", lost ");
  console_write_i32((int32_t)n.lost);
  console_write(", skipped ");
  console_write_i32((int32_t)n.skipped);
  console_write(", failed polls ");
  console_write_i32((int32_t)failed_polls);
  console_write("\n");
  console_write(attitude_ok && counts_ok ? "PASS: attitude within tolerance\n"
                                         : "FAIL: attitude or counters off\n");
  console_exit(attitude_ok && counts_ok);
}
