// SPDX-License-Identifier: MIT
/* examples/common — text output and the end of a demo run. On the QEMU
 * boards it is ARM semihosting (SYS_WRITE0, SYS_EXIT: the QEMU process
 * exits 0 or 1); on a host, stdout and exit(). On your board: a UART, or
 * nothing at all. No stdio, no float formatting: numbers print as integers
 * (attitudes in millionths). */
#ifndef SORA_EXAMPLES_CONSOLE_H_
#define SORA_EXAMPLES_CONSOLE_H_

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

void console_write(const char* s);
void console_write_i32(int32_t v);
/* A Q2.30 word (value * 2^30) as a decimal with 6 places, rounded to nearest. */
void console_write_q30(int32_t q30);
/* Ends the demo: exit status 0 when ok, else 1. */
void console_exit(int ok)
#if defined(__GNUC__)
    __attribute__((noreturn))
#endif
    ;

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* SORA_EXAMPLES_CONSOLE_H_ */
