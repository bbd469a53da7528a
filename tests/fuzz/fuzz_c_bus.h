/* SPDX-License-Identifier: MIT */
/* A C platform (sora_port.h) whose transfers take their outcome and read
 * bytes from the fuzzer: the status is whatever int the input says, as a C
 * HAL may return any value, in range or not. */
#ifndef SORA_FUZZ_C_BUS_H_
#define SORA_FUZZ_C_BUS_H_

#include <stddef.h>
#include <stdint.h>

#include "sora/port/sora_port.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct sora_fuzz_c_bus {
  const uint8_t* data;
  size_t size;
  size_t pos;
  unsigned long transactions;
  /* Transfers whose platform status was invalid_argument: a driver passes
   * a bus status through, so a poll may then return it. */
  unsigned long invalid_argument_returned;
} sora_fuzz_c_bus;

/* Fills the platform structs with this bus's callbacks. */
void sora_fuzz_c_bus_platform(sora_fuzz_c_bus* bus, sora_port_spi* spi, sora_port_i2c* i2c,
                              sora_port_delay* delay);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* SORA_FUZZ_C_BUS_H_ */
