// SPDX-License-Identifier: MIT
/* The C test platform (port_c_platform.c), callable from C and C++. */
#ifndef SORA_TESTS_PORT_C_PLATFORM_H_
#define SORA_TESTS_PORT_C_PLATFORM_H_

#include "sora/port/sora_port.h"

#ifdef __cplusplus
extern "C" {
#endif

struct c_loopback {
  int calls;
  int fail;
  uint8_t last_address;
  size_t last_len;
  /* SPI: the last transaction's header and payload pointers as sora passed
   * them (the payload must be the caller's own buffer, never a copy). */
  size_t last_header_len;
  uint8_t last_header0;
  const uint8_t* last_tx;
  uint8_t* last_rx;
  uint32_t delay_us_total;
  /* When use_code is set, the transfer functions return `code` as is, any
   * int a careless HAL might produce (sora must map it, never trust it). */
  int use_code;
  int code;
};

sora_port_spi c_loopback_spi(struct c_loopback* lb);
sora_port_i2c c_loopback_i2c(struct c_loopback* lb);
sora_port_delay c_loopback_delay(struct c_loopback* lb);

#ifdef __cplusplus
}
#endif

#endif
