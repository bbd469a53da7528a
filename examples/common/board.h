// SPDX-License-Identifier: MIT
/* examples/common — what an example firmware needs from its board: a 1 kHz
 * tick, a delay, the gyro's SPI transaction and (optionally) the gyro's
 * data-ready interrupt. Every function here is yours to write for your
 * MCU; board_template.c is the skeleton, board_qemu_sim.c the version that
 * runs in QEMU against a simulated chip, board_host_sim.c on a PC. */
#ifndef SORA_EXAMPLES_BOARD_H_
#define SORA_EXAMPLES_BOARD_H_

#include <stddef.h>
#include <stdint.h>

#include "sora/port/sora_port.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Clocks, the 1 kHz tick (SysTick), the gyro's SPI peripheral and pins. */
void board_init(void);

/* Milliseconds since board_init (the SysTick count; wraps after 49 days). */
uint32_t board_millis(void);

/* A sora_port_delay function: waits at least `us` microseconds. Used only
 * while the driver resets and configures the chip. */
void board_delay_us(void* context, uint32_t us);

/* A sora_port_spi function (its contract: sora_port.h): chip select low,
 * header_len bytes out of header, then len bytes out of tx or (tx NULL)
 * len bytes into rx, chip select high. */
sora_port_status board_gyro_spi_transact(void* context, const uint8_t* header, size_t header_len,
                                         const uint8_t* tx, uint8_t* rx, size_t len);

/* Sleeps until the next interrupt (WFI). */
void board_wait_for_interrupt(void);

/* Enables the gyro's data-ready (FIFO watermark) interrupt and calls
 * handler from it. Returns 0, or -1 when the board has no such line. */
int board_enable_gyro_interrupt(void (*handler)(void));

/* Masks / unmasks interrupts around a read of what the handler writes. */
void board_irq_disable(void);
void board_irq_enable(void);

/* Simulated boards only: from the chip's next sample on, `samples` samples
 * at counts / lsb_per_dps deg/s, then zero (the scripted motion the demo
 * checks its attitude against). Returns the samples still to come. */
void board_sim_start_motion(const int16_t counts[3], double lsb_per_dps, uint32_t samples);
uint32_t board_sim_motion_left(void);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* SORA_EXAMPLES_BOARD_H_ */
