/* SPDX-License-Identifier: MIT */
#include "fuzz_c_bus.h"

static uint8_t take(sora_fuzz_c_bus* b) {
  return b->pos < b->size ? b->data[b->pos++] : 0u;
}

/* One status byte: below 0xE0 the transfer succeeds; otherwise the byte
 * minus 0xE0 is returned as the status, 0..31: the five codes of
 * sora_port.h and values no code has. Past the input: a dead bus. */
static sora_port_status outcome(sora_fuzz_c_bus* b) {
  if (b->pos >= b->size) return SORA_PORT_UNAVAILABLE;
  const uint8_t s = take(b);
  ++b->transactions;
  if (s < 0xE0u) return SORA_PORT_OK;
  if (s - 0xE0u == (unsigned)SORA_PORT_INVALID_ARGUMENT) ++b->invalid_argument_returned;
  return (sora_port_status)(s - 0xE0u);
}

/* A byte of input for every byte clocked (the header's and a write's are
 * dropped), as the old full-duplex transfer took them, so the committed
 * regression inputs replay the same paths. */
static sora_port_status spi_transact(void* context, const uint8_t* header, size_t header_len,
                                     const uint8_t* tx, uint8_t* rx, size_t len) {
  sora_fuzz_c_bus* b = (sora_fuzz_c_bus*)context;
  const sora_port_status s = outcome(b);
  size_t i;
  (void)header;
  for (i = 0; i < header_len; ++i) (void)take(b);
  for (i = 0; i < len; ++i) {
    const uint8_t v = take(b);
    if (tx == NULL) rx[i] = v;
  }
  return s;
}

static sora_port_status i2c_write_read(void* context, uint8_t address_7bit, const uint8_t* tx,
                                       size_t tx_len, uint8_t* rx, size_t rx_len) {
  sora_fuzz_c_bus* b = (sora_fuzz_c_bus*)context;
  const sora_port_status s = outcome(b);
  (void)address_7bit;
  (void)tx;
  (void)tx_len;
  for (size_t i = 0; i < rx_len; ++i) rx[i] = take(b);
  return s;
}

static void delay_us(void* context, uint32_t microseconds) {
  (void)context;
  (void)microseconds;
}

void sora_fuzz_c_bus_platform(sora_fuzz_c_bus* bus, sora_port_spi* spi, sora_port_i2c* i2c,
                              sora_port_delay* delay) {
  spi->context = bus;
  spi->transact = spi_transact;
  i2c->context = bus;
  i2c->write_read = i2c_write_read;
  delay->context = bus;
  delay->delay_us = delay_us;
}
