// SPDX-License-Identifier: MIT
// sora target support — vector table, reset handler and the few C library
// functions GCC may emit calls to (memcpy, memset, memmove) for images linked
// with -nostdlib. Boots from a vector table at address 0 (QEMU mps2-an38x,
// mps2-an500, microbit).
#include <cstddef>
#include <cstdint>

#include "semihost.hpp"

extern "C" {
extern std::uint32_t __stack_top;
extern std::uint32_t __data_load;
extern std::uint32_t __data_start;
extern std::uint32_t __data_end;
extern std::uint32_t __bss_start;
extern std::uint32_t __bss_end;
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();

int main();
[[noreturn]] void Reset_Handler();
void Fault_Handler();
void SysTick_Handler();

// Byte loops; this file is compiled with -fno-tree-loop-distribute-patterns so
// GCC cannot turn them back into calls to themselves.
void* memcpy(void* dst, const void* src, std::size_t n) {
  auto* d = static_cast<unsigned char*>(dst);
  const auto* s = static_cast<const unsigned char*>(src);
  while (n--) *d++ = *s++;
  return dst;
}
void* memmove(void* dst, const void* src, std::size_t n) {
  auto* d = static_cast<unsigned char*>(dst);
  const auto* s = static_cast<const unsigned char*>(src);
  if (d < s) {
    while (n--) *d++ = *s++;
  } else {
    while (n--) d[n] = s[n];
  }
  return dst;
}
void* memset(void* dst, int c, std::size_t n) {
  auto* d = static_cast<unsigned char*>(dst);
  while (n--) *d++ = static_cast<unsigned char>(c);
  return dst;
}
}

using Handler = void (*)();

__attribute__((section(".vectors"), used)) const Handler sora_vectors[16] = {
    reinterpret_cast<Handler>(&__stack_top),
    Reset_Handler,
    Fault_Handler,  // NMI
    Fault_Handler,  // HardFault
    Fault_Handler,  // MemManage
    Fault_Handler,  // BusFault
    Fault_Handler,  // UsageFault
    nullptr,
    nullptr,
    nullptr,
    nullptr,
    Fault_Handler,  // SVCall
    Fault_Handler,  // DebugMon
    nullptr,
    Fault_Handler,  // PendSV
    SysTick_Handler,
};

void Fault_Handler() {
  sora_target::write("FAULT: CPU exception\n");
  sora_target::exit(false);
}

__attribute__((weak)) void SysTick_Handler() {}

void Reset_Handler() {
#if defined(__ARM_FP)
  // CPACR: full access to CP10/CP11 (the FPU) before any floating-point code.
  *reinterpret_cast<volatile std::uint32_t*>(0xE000ED88u) |= 0xFu << 20;
  __asm__ volatile("dsb\n\tisb" ::: "memory");
#endif
  const std::uint32_t* src = &__data_load;
  for (std::uint32_t* p = &__data_start; p < &__data_end;) *p++ = *src++;
  for (std::uint32_t* p = &__bss_start; p < &__bss_end;) *p++ = 0;
  for (auto** f = __init_array_start; f < __init_array_end; ++f) (*f)();
  sora_target::exit(main() == 0);
}
