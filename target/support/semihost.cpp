// SPDX-License-Identifier: MIT
#include "semihost.hpp"

namespace sora_target {
namespace {

constexpr int kSysWrite0 = 0x04;
constexpr int kSysExit = 0x18;
constexpr std::uint32_t kAdpStoppedApplicationExit = 0x20026;  // exit status 0
constexpr std::uint32_t kAdpStoppedRunTimeError = 0x20023;     // exit status 1

int semihost_call(int op, const void* arg) {
  register int r0 __asm__("r0") = op;
  register const void* r1 __asm__("r1") = arg;
  __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

}  // namespace

void write(const char* s) {
  (void)semihost_call(kSysWrite0, s);
}

void write_u32(std::uint32_t v) {
  char buf[11];
  int i = 10;
  buf[i] = '\0';
  do {
    buf[--i] = static_cast<char>('0' + v % 10u);
    v /= 10u;
  } while (v != 0u);
  write(buf + i);
}

void write_i64(std::int64_t v) {
  std::uint64_t m = v < 0 ? 0u - static_cast<std::uint64_t>(v) : static_cast<std::uint64_t>(v);
  char buf[22];
  int i = 21;
  buf[i] = '\0';
  do {
    buf[--i] = static_cast<char>('0' + m % 10u);
    m /= 10u;
  } while (m != 0u);
  if (v < 0) buf[--i] = '-';
  write(buf + i);
}

void write_hex(std::uint32_t v) {
  char buf[11] = "0x00000000";
  for (int i = 0; i < 8; ++i) {
    buf[9 - i] = "0123456789abcdef"[v & 0xFu];
    v >>= 4;
  }
  write(buf);
}

void write_sci(double x) {
  if (x != x) return write("nan");
  if (x < 0) {
    write("-");
    x = -x;
  }
  if (x > 1e308) return write("inf");
  if (x == 0.0) return write("0");
  int e = 0;
  while (x >= 10.0) {
    x /= 10.0;
    ++e;
  }
  while (x < 1.0) {
    x *= 10.0;
    --e;
  }
  auto m = static_cast<std::uint32_t>(x * 1000.0 + 0.5);  // 4 digits
  if (m >= 10000u) {
    m /= 10u;
    ++e;
  }
  char buf[16];
  buf[0] = static_cast<char>('0' + m / 1000u);
  buf[1] = '.';
  buf[2] = static_cast<char>('0' + m / 100u % 10u);
  buf[3] = static_cast<char>('0' + m / 10u % 10u);
  buf[4] = static_cast<char>('0' + m % 10u);
  buf[5] = 'e';
  buf[6] = e < 0 ? '-' : '+';
  const int ae = e < 0 ? -e : e;
  int n = 7;
  if (ae >= 100) buf[n++] = static_cast<char>('0' + ae / 100);
  buf[n++] = static_cast<char>('0' + ae / 10 % 10);
  buf[n++] = static_cast<char>('0' + ae % 10);
  buf[n] = '\0';
  write(buf);
}

void exit(bool ok) {
  for (;;) {
    (void)semihost_call(kSysExit, reinterpret_cast<const void*>(static_cast<std::uintptr_t>(
                                      ok ? kAdpStoppedApplicationExit : kAdpStoppedRunTimeError)));
  }
}

}  // namespace sora_target
