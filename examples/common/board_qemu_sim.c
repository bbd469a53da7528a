// SPDX-License-Identifier: MIT
/* examples/common — board.h for the QEMU boards (microbit: Cortex-M0 at
 * 16 MHz; mps2-an386: Cortex-M4 at 25 MHz), with the gyro simulated: the
 * ICM-42688-P register-file model (sim_gyro.h) answers the SPI transfers,
 * its clock following SysTick, so the driver sees a chip running in real
 * time. Replace this file with your board's (board_template.c). */
#include <stdint.h>

#include "board.h"
#include "console.h"
#include "sim_gyro.h"

#ifndef BOARD_CORE_CLOCK_HZ
#error "BOARD_CORE_CLOCK_HZ: the core clock SysTick counts (16000000 microbit, 25000000 mps2)"
#endif
#ifndef BOARD_GYRO_IRQN
#define BOARD_GYRO_IRQN 10 /* external interrupt the data-ready line is wired to */
#endif
/* The simulated INT1 line rises every BOARD_GYRO_IRQ_PERIOD_MS ms (a FIFO
 * watermark of 4 samples at 1 kHz). */
#define BOARD_GYRO_IRQ_PERIOD_MS 4u

/* ARMv6-M / ARMv7-M system registers (ARM DDI 0419 / DDI 0403, B3). */
#define SYST_CSR (*(volatile uint32_t*)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t*)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t*)0xE000E018u)
#define NVIC_ISER0 (*(volatile uint32_t*)0xE000E100u)
#define NVIC_ISPR0 (*(volatile uint32_t*)0xE000E200u)

#define TICK_RELOAD (BOARD_CORE_CLOCK_HZ / 1000u - 1u)

/* Written by SysTick_Handler, read by the main loop: volatile, and a single
 * aligned 32-bit word, so each read is atomic on Cortex-M. */
static volatile uint32_t g_millis;
/* Set once before the interrupt is enabled, read by its handler. */
static void (*volatile g_gyro_handler)(void);

void SysTick_Handler(void) {
  const uint32_t ms = g_millis + 1u;
  g_millis = ms;
  if (g_gyro_handler != 0 && ms % BOARD_GYRO_IRQ_PERIOD_MS == 0u) {
    NVIC_ISPR0 = 1u << BOARD_GYRO_IRQN; /* the simulated INT1 edge */
  }
}

void Gyro_IRQHandler(void) {
  void (*handler)(void) = g_gyro_handler;
  if (handler != 0) handler();
}

void HardFault_Handler(void) {
  console_write("FAULT: HardFault\n");
  console_exit(0);
}

void board_init(void) {
  SYST_RVR = TICK_RELOAD;
  SYST_CVR = 0u;
  SYST_CSR = 0x7u; /* processor clock, interrupt, enable */
  (void)sim_gyro_init(SIM_GYRO_ICM42688);
}

uint32_t board_millis(void) {
  return g_millis;
}

/* Time in ns from SysTick: the millisecond count and the counter within it
 * (counting down). Read twice around the counter so a tick between the two
 * reads is seen. */
static uint64_t board_time_ns(void) {
  uint32_t ms, cvr;
  do {
    ms = g_millis;
    cvr = SYST_CVR;
  } while (ms != g_millis);
  const uint32_t in_tick = TICK_RELOAD - (cvr > TICK_RELOAD ? TICK_RELOAD : cvr);
  return (uint64_t)ms * 1000000u + (uint64_t)in_tick * 1000000u / (TICK_RELOAD + 1u);
}

void board_delay_us(void* context, uint32_t us) {
  (void)context;
  const uint64_t until = board_time_ns() + (uint64_t)us * 1000u;
  while (board_time_ns() < until) {
  }
}

sora_port_status board_gyro_spi_transact(void* context, const uint8_t* header, size_t header_len,
                                         const uint8_t* tx, uint8_t* rx, size_t len) {
  (void)context;
  sim_gyro_advance_to_ns(board_time_ns()); /* the chip has run until now */
  const sora_port_spi chip = sim_gyro_spi();
  return chip.transact(chip.context, header, header_len, tx, rx, len);
}

void board_wait_for_interrupt(void) {
  __asm__ volatile("wfi" ::: "memory");
}

int board_enable_gyro_interrupt(void (*handler)(void)) {
  g_gyro_handler = handler;
  NVIC_ISER0 = 1u << BOARD_GYRO_IRQN;
  return 0;
}

void board_irq_disable(void) {
  __asm__ volatile("cpsid i" ::: "memory");
}
void board_irq_enable(void) {
  __asm__ volatile("cpsie i" ::: "memory");
}

void board_sim_start_motion(const int16_t counts[3], double lsb_per_dps, uint32_t samples) {
  const double dps[3] = {counts[0] / lsb_per_dps, counts[1] / lsb_per_dps, counts[2] / lsb_per_dps};
  sim_gyro_set_rate_dps(dps, samples);
}

uint32_t board_sim_motion_left(void) {
  return sim_gyro_rate_ticks_left();
}
