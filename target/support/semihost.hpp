// SPDX-License-Identifier: MIT
// sora target support — ARM semihosting (output and exit status under QEMU or
// a debugger) and a tiny formatter. No stdio: everything goes through
// SYS_WRITE0, one string at a time.
#pragma once

#include <cstdint>

namespace sora_target {

/// Writes a NUL-terminated string to the host console (SYS_WRITE0).
void write(const char* s);
/// Writes an unsigned / signed decimal, a 0x-prefixed 8-digit hex word.
void write_u32(std::uint32_t v);
void write_i64(std::int64_t v);
void write_hex(std::uint32_t v);
/// Writes |x| in scientific notation with 4 significant digits (e.g. 1.234e-07),
/// enough for error reports; NaN/Inf print as "nan"/"inf".
void write_sci(double x);
/// Ends the program: the host (QEMU) exits 0 when ok, 1 otherwise (SYS_EXIT).
[[noreturn]] void exit(bool ok);

}  // namespace sora_target
