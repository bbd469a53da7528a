// SPDX-License-Identifier: MIT
/* examples/common — board.h on a PC: the simulated ICM-42688-P (sim_gyro.h)
 * on a virtual clock. Waiting for an interrupt moves the clock to the next
 * 1 ms tick; a delay moves it by the time asked. Runs in no time. */
#include <stdint.h>

#include "board.h"
#include "sim_gyro.h"

void board_init(void) {
  (void)sim_gyro_init(SIM_GYRO_ICM42688);
}

uint32_t board_millis(void) {
  return (uint32_t)(sim_gyro_now_ns() / 1000000u);
}

void board_delay_us(void* context, uint32_t us) {
  (void)context;
  sim_gyro_advance_ns((uint64_t)us * 1000u);
}

sora_port_status board_gyro_spi_transact(void* context, const uint8_t* header, size_t header_len,
                                         const uint8_t* tx, uint8_t* rx, size_t len) {
  (void)context;
  const sora_port_spi chip = sim_gyro_spi();
  return chip.transact(chip.context, header, header_len, tx, rx, len);
}

void board_wait_for_interrupt(void) {
  sim_gyro_advance_to_ns((sim_gyro_now_ns() / 1000000u + 1u) * 1000000u);
}

int board_enable_gyro_interrupt(void (*handler)(void)) {
  (void)handler;
  return -1; /* a PC has no INT1 line: poll from the loop */
}

void board_irq_disable(void) {}
void board_irq_enable(void) {}

void board_sim_start_motion(const int16_t counts[3], double lsb_per_dps, uint32_t samples) {
  const double dps[3] = {counts[0] / lsb_per_dps, counts[1] / lsb_per_dps, counts[2] / lsb_per_dps};
  sim_gyro_set_rate_dps(dps, samples);
}

uint32_t board_sim_motion_left(void) {
  return sim_gyro_rate_ticks_left();
}
