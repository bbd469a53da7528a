// SPDX-License-Identifier: MIT
/* A C99 translation unit using sora_port.h the way C firmware does: the
 * platform functions and the structs that carry them. The bus tests drive
 * the C++ drivers through these. */
#include "sora/port/sora_port.h"

#include "port_c_platform.h"

static sora_port_status loopback_transact(void* context, const uint8_t* header, size_t header_len,
                                          const uint8_t* tx, uint8_t* rx, size_t len) {
  struct c_loopback* lb = (struct c_loopback*)context;
  size_t i;
  lb->calls++;
  if (lb->use_code) return lb->code;
  if (lb->fail) return SORA_PORT_UNAVAILABLE;
  lb->last_header_len = header_len;
  lb->last_header0 = header[0];
  lb->last_tx = tx;
  lb->last_rx = rx;
  lb->last_len = len;
  if (rx != NULL) {
    for (i = 0; i < len; ++i) rx[i] = (uint8_t)((header[0] ^ 0xFFu) + i); /* ~header + offset */
  }
  return SORA_PORT_OK;
}

static sora_port_status loopback_write_read(void* context, uint8_t address_7bit, const uint8_t* tx,
                                            size_t tx_len, uint8_t* rx, size_t rx_len) {
  struct c_loopback* lb = (struct c_loopback*)context;
  size_t i;
  lb->calls++;
  lb->last_address = address_7bit;
  lb->last_len = tx_len;
  if (lb->use_code) return lb->code;
  if (lb->fail) return SORA_PORT_UNAVAILABLE;
  for (i = 0; i < rx_len; ++i) rx[i] = (uint8_t)(tx[0] + i); /* register number + offset */
  return SORA_PORT_OK;
}

static void count_delay(void* context, uint32_t microseconds) {
  struct c_loopback* lb = (struct c_loopback*)context;
  lb->delay_us_total += microseconds;
}

sora_port_spi c_loopback_spi(struct c_loopback* lb) {
  sora_port_spi spi;
  spi.context = lb;
  spi.transact = loopback_transact;
  return spi;
}

sora_port_i2c c_loopback_i2c(struct c_loopback* lb) {
  sora_port_i2c i2c;
  i2c.context = lb;
  i2c.write_read = loopback_write_read;
  return i2c;
}

sora_port_delay c_loopback_delay(struct c_loopback* lb) {
  sora_port_delay d;
  d.context = lb;
  d.delay_us = count_delay;
  return d;
}
