// SPDX-License-Identifier: MIT
/* sora::port — the platform seam for firmware written in C (C99 and C++).
 *
 * A sensor node's C code fills one of these structs with a function pointer
 * and an opaque context (its HAL handle, chip-select pin, ...) and hands it
 * to sora. C++ code wraps it with sora::port::CSpiDevice / CI2cDevice /
 * CDelay (sora/port/c_platform.hpp), which turn it into the bus interfaces
 * the drivers use. Nothing here allocates; sora never frees the context.
 */
#ifndef SORA_PORT_SORA_PORT_H_
#define SORA_PORT_SORA_PORT_H_

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Status codes a platform function returns. The values equal those of
 * sora::Status (sora/status.hpp); c_platform.hpp checks that at compile time.
 *
 * sora_port_status is a plain int, not the enum type: a C function may return
 * any int, and in C++ an enum object holding a value outside its enumerators'
 * range is undefined behaviour. sora maps every code it does not know to
 * unavailable (c_platform.hpp), so a stray value can never read as success. */
enum sora_port_status_code {
  SORA_PORT_OK = 0,
  SORA_PORT_INVALID_ARGUMENT = 3,
  SORA_PORT_UNAVAILABLE = 14,      /* bus error, NACK, peripheral busy */
  SORA_PORT_DEADLINE_EXCEEDED = 4, /* the transfer timed out */
  SORA_PORT_DATA_LOSS = 15         /* fewer bytes moved than asked (cut short) */
};
typedef int sora_port_status;

/* One SPI transaction under one chip select, the C form of
 * sora::port::SpiDevice::transact (sora/port/bus.hpp):
 *   assert this device's chip select;
 *   clock header_len bytes out of header (bytes clocked in are discarded);
 *   then, if tx is not NULL, clock len bytes out of tx (bytes in discarded),
 *   or, if rx is not NULL, clock len bytes into rx (the bytes sent on MOSI
 *   meanwhile are yours to choose: your idle level, 0x00 or 0xFF; no
 *   supported chip samples MOSI during read data);
 *   release chip select (held across header and payload, never between).
 * sora guarantees header != NULL, header_len >= 1, len >= 1, exactly one of
 * tx and rx non-NULL, and no overlap between the buffers. Clock them in
 * place: they are the caller's own buffers, no copy is needed.
 * Return SORA_PORT_OK, SORA_PORT_UNAVAILABLE (bus error, peripheral busy),
 * SORA_PORT_DEADLINE_EXCEEDED (timed out) or SORA_PORT_DATA_LOSS (fewer
 * bytes moved than asked). */
typedef struct sora_port_spi {
  void* context;
  sora_port_status (*transact)(void* context, const uint8_t* header, size_t header_len,
                               const uint8_t* tx, uint8_t* rx, size_t len);
} sora_port_spi;

/* I2C write-then-read to a 7-bit address: START, address+W, tx_len bytes,
 * then (if rx_len > 0) repeated START, address+R, rx_len bytes, STOP.
 * rx_len == 0 is a plain write. Return SORA_PORT_UNAVAILABLE on a NACK. */
typedef struct sora_port_i2c {
  void* context;
  sora_port_status (*write_read)(void* context, uint8_t address_7bit, const uint8_t* tx,
                                 size_t tx_len, uint8_t* rx, size_t rx_len);
} sora_port_i2c;

/* Busy-wait or sleep for at least the given number of microseconds. Used
 * only while resetting and configuring a chip (bounded polling). */
typedef struct sora_port_delay {
  void* context;
  void (*delay_us)(void* context, uint32_t microseconds);
} sora_port_delay;

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* SORA_PORT_SORA_PORT_H_ */
