// SPDX-License-Identifier: MIT
/* examples/common — board.h for YOUR board: the skeleton to fill in. Built
 * instead of board_qemu_sim.c with -DEXAMPLE_SIMULATED_GYRO=OFF; it
 * compiles as is (every function a stub), so the image links, but it talks
 * to no chip until the TODOs are done. */
#include <stdint.h>

#include "board.h"

/* Written by SysTick_Handler, read by the main loop: volatile, one aligned
 * 32-bit word (atomic to read on Cortex-M). */
static volatile uint32_t g_millis;
static void (*volatile g_gyro_handler)(void);

void SysTick_Handler(void) {
  g_millis = g_millis + 1u;
}

void Gyro_IRQHandler(void) {
  /* TODO: clear your GPIO/EXTI pending flag for the gyro's INT1 pin first. */
  void (*handler)(void) = g_gyro_handler;
  if (handler != 0) handler();
}

void board_init(void) {
  /* TODO: clocks; SysTick at 1 kHz (SYST_RVR = core_hz / 1000 - 1,
   * SYST_CVR = 0, SYST_CSR = 7); the SPI peripheral (mode 0 or 3, <= 24 MHz
   * for the ICM-42688-P, DS-000347 Table 6) and the chip-select GPIO, high. */
}

uint32_t board_millis(void) {
  return g_millis;
}

void board_delay_us(void* context, uint32_t us) {
  (void)context;
  /* TODO: a timer-based wait. This fallback rounds up to whole ticks. */
  const uint32_t start = g_millis;
  const uint32_t ticks = us / 1000u + 2u; /* +2: the first tick may be partial */
  while (g_millis - start < ticks) {
  }
}

sora_port_status board_gyro_spi_transact(void* context, const uint8_t* header, size_t header_len,
                                         const uint8_t* tx, uint8_t* rx, size_t len) {
  (void)context;
  /* TODO: CS low; for each header byte: write it, wait RXNE, drop the data
   * register; then for each of len bytes: write tx[i] (or, tx NULL, any
   * byte, e.g. 0x00), wait RXNE, read the data register into rx[i] (or, rx
   * NULL, drop it); CS high (held low from the first byte to the last).
   * Return SORA_PORT_DEADLINE_EXCEEDED if the peripheral hangs,
   * SORA_PORT_UNAVAILABLE on a bus error. */
  (void)header;
  (void)header_len;
  (void)tx;
  (void)rx;
  (void)len;
  return SORA_PORT_UNAVAILABLE;
}

void board_wait_for_interrupt(void) {
  __asm__ volatile("wfi" ::: "memory");
}

int board_enable_gyro_interrupt(void (*handler)(void)) {
  /* TODO: route the INT1 pin to an EXTI line, rising edge; enable it in
   * the NVIC; return -1 if INT1 is not wired. */
  g_gyro_handler = handler;
  return -1;
}

void board_irq_disable(void) {
  __asm__ volatile("cpsid i" ::: "memory");
}
void board_irq_enable(void) {
  __asm__ volatile("cpsie i" ::: "memory");
}

void board_sim_start_motion(const int16_t counts[3], double lsb_per_dps, uint32_t samples) {
  (void)counts;
  (void)lsb_per_dps;
  (void)samples;
}
uint32_t board_sim_motion_left(void) {
  return 0;
}
