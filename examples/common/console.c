// SPDX-License-Identifier: MIT
/* examples/common — console.h over ARM semihosting (bare metal) or stdio. */
#include "console.h"

#if defined(__arm__) && !defined(__linux__)

/* ARM semihosting: r0 = operation, r1 = argument, BKPT 0xAB (Thumb). */
static int semihost(int op, const void* arg) {
  register int r0 __asm__("r0") = op;
  register const void* r1 __asm__("r1") = arg;
  __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}
#define SYS_WRITE0 0x04
#define SYS_EXIT 0x18
#define ADP_STOPPED_APPLICATION_EXIT 0x20026 /* exit status 0 */
#define ADP_STOPPED_RUN_TIME_ERROR 0x20023   /* exit status 1 */

void console_write(const char* s) {
  (void)semihost(SYS_WRITE0, s);
}

void console_exit(int ok) {
  for (;;) {
    (void)semihost(SYS_EXIT, (const void*)(uintptr_t)(ok ? ADP_STOPPED_APPLICATION_EXIT
                                                         : ADP_STOPPED_RUN_TIME_ERROR));
  }
}

#else

#include <stdio.h>
#include <stdlib.h>

void console_write(const char* s) {
  fputs(s, stdout);
}

void console_exit(int ok) {
  fflush(stdout);
  exit(ok ? 0 : 1);
}

#endif

/* Unsigned decimal of v, at least min_digits digits (zero padded). */
static void write_u32_padded(uint32_t v, int min_digits) {
  char buf[12];
  int i = 11;
  buf[i] = '\0';
  do {
    buf[--i] = (char)('0' + v % 10u);
    v /= 10u;
    --min_digits;
  } while (v != 0u || min_digits > 0);
  console_write(buf + i);
}

void console_write_i32(int32_t v) {
  if (v < 0) console_write("-");
  write_u32_padded(v < 0 ? 0u - (uint32_t)v : (uint32_t)v, 1);
}

void console_write_q30(int32_t q30) {
  /* |q30| * 10^6 / 2^30, rounded to nearest: |q30| <= 2^31, so the product
   * fits in 64 bits. */
  const uint64_t mag = q30 < 0 ? 0u - (uint64_t)(int64_t)q30 : (uint64_t)q30;
  const uint64_t micro = (mag * 1000000u + (1u << 29)) >> 30;
  if (q30 < 0) console_write("-");
  write_u32_padded((uint32_t)(micro / 1000000u), 1);
  console_write(".");
  write_u32_padded((uint32_t)(micro % 1000000u), 6);
}
