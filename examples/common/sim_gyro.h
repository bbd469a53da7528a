// SPDX-License-Identifier: MIT
/* examples/common — a simulated gyro chip behind the C platform structs of
 * sora/port/sora_port.h, for the examples and the C API tests: one of the
 * simulator's heap-free register-file chip models (host_sim/include/sora/
 * sim/chip/) on a virtual clock, answering SPI and I2C transfers exactly as
 * the datasheet chip would. On real hardware your SPI/I2C functions replace
 * it (see each example's README).
 *
 * One chip at a time, in static storage (this is board code, not library
 * code). The input rate is a sample-and-hold: `ticks` samples at the rate
 * set, then zero, so a test knows exactly which rotation the chip measured.
 */
#ifndef SORA_EXAMPLES_SIM_GYRO_H_
#define SORA_EXAMPLES_SIM_GYRO_H_

#include <stdint.h>

#include "sora/port/sora_port.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum sim_gyro_chip {
  SIM_GYRO_ICM42688 = 1, /* TDK ICM-42688-P, I2C address 0x68 */
  SIM_GYRO_L3GD20H = 2   /* ST L3GD20H, I2C address 0x6B (SDO/SA0 high) */
} sim_gyro_chip;

/* Powers the chip on at virtual time 0 with a zero rate. Returns 0, or -1
 * for an unknown chip. */
int sim_gyro_init(sim_gyro_chip chip);

/* From the chip's next sample on, `ticks` samples at rate_dps (deg/s, sensor
 * axes), then zero again. */
void sim_gyro_set_rate_dps(const double rate_dps[3], uint32_t ticks);

/* Samples still to be made at the rate set (0: the rate is back to zero). */
uint32_t sim_gyro_rate_ticks_left(void);

/* The chip's bus and a delay that advances the virtual clock by the time
 * asked for (for hosts; firmware waits on its own timer instead). */
sora_port_spi sim_gyro_spi(void);
sora_port_i2c sim_gyro_i2c(void);
sora_port_delay sim_gyro_delay(void);

/* Virtual time, ns. advance_to never moves it backwards. */
uint64_t sim_gyro_now_ns(void);
void sim_gyro_advance_ns(uint64_t dt_ns);
void sim_gyro_advance_to_ns(uint64_t t_ns);

/* The chip's sample period in ns once its sensor runs (0 before). */
uint32_t sim_gyro_period_ns(void);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* SORA_EXAMPLES_SIM_GYRO_H_ */
