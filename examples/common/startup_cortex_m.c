// SPDX-License-Identifier: MIT
/* examples/common — start-up for a Cortex-M0/M0+/M3/M4/M7: the vector table
 * (ARMv6-M / ARMv7-M: initial stack pointer, 15 system exceptions, then the
 * device's external interrupts), and the reset handler that enables the FPU
 * (when built for one), copies .data from flash, zeroes .bss, runs C++
 * constructors and calls main(). Symbols come from cortex_m.ld.in.
 *
 * Handlers are weak: define one with the same name anywhere to use it. On
 * your MCU, rename the external interrupt entries after its reference
 * manual (or take the vendor's start-up file instead of this one). */
#include <stdint.h>

extern uint32_t __stack_top;
extern uint32_t __data_load, __data_start, __data_end;
extern uint32_t __bss_start, __bss_end;
extern void (*__init_array_start[])(void);
extern void (*__init_array_end[])(void);

int main(void);

void Reset_Handler(void);
void Default_Handler(void);
#define WEAK_DEFAULT __attribute__((weak, alias("Default_Handler")))
void NMI_Handler(void) WEAK_DEFAULT;
void HardFault_Handler(void) WEAK_DEFAULT;
void MemManage_Handler(void) WEAK_DEFAULT;
void BusFault_Handler(void) WEAK_DEFAULT;
void UsageFault_Handler(void) WEAK_DEFAULT;
void SVC_Handler(void) WEAK_DEFAULT;
void DebugMon_Handler(void) WEAK_DEFAULT;
void PendSV_Handler(void) WEAK_DEFAULT;
void SysTick_Handler(void) WEAK_DEFAULT;
/* The external interrupt the gyro's data-ready pin drives (its number is
 * BOARD_GYRO_IRQN; 10 unless the build says otherwise). */
void Gyro_IRQHandler(void) WEAK_DEFAULT;

#ifndef BOARD_GYRO_IRQN
#define BOARD_GYRO_IRQN 10
#endif
/* External interrupts in the table: 32 (an nRF51 has 26, the MPS2 FPGA
 * images 32 and more; raise it for your part). */
#define EXTERNAL_IRQS 32

typedef void (*handler_t)(void);

__attribute__((section(".vectors"), used)) const handler_t vector_table[16 + EXTERNAL_IRQS] = {
    (handler_t)(uintptr_t)&__stack_top,
    Reset_Handler,
    NMI_Handler,
    HardFault_Handler,
    MemManage_Handler,  /* ARMv7-M; reserved on ARMv6-M */
    BusFault_Handler,   /* ARMv7-M */
    UsageFault_Handler, /* ARMv7-M */
    0,
    0,
    0,
    0,
    SVC_Handler,
    DebugMon_Handler, /* ARMv7-M */
    0,
    PendSV_Handler,
    SysTick_Handler,
/* External interrupts 0..31: Gyro_IRQHandler at BOARD_GYRO_IRQN. */
#define IRQ(n) ((n) == BOARD_GYRO_IRQN ? Gyro_IRQHandler : Default_Handler)
    /* clang-format off */
    IRQ(0),  IRQ(1),  IRQ(2),  IRQ(3),  IRQ(4),  IRQ(5),  IRQ(6),  IRQ(7),
    IRQ(8),  IRQ(9),  IRQ(10), IRQ(11), IRQ(12), IRQ(13), IRQ(14), IRQ(15),
    IRQ(16), IRQ(17), IRQ(18), IRQ(19), IRQ(20), IRQ(21), IRQ(22), IRQ(23),
    IRQ(24), IRQ(25), IRQ(26), IRQ(27), IRQ(28), IRQ(29), IRQ(30), IRQ(31),
/* clang-format on */
#undef IRQ
};

/* An unexpected interrupt: stop here, where a debugger shows which (IPSR). */
void Default_Handler(void) {
  for (;;) {
  }
}

void Reset_Handler(void) {
#if defined(__ARM_FP)
  /* CPACR (0xE000ED88): full access to CP10/CP11 before any FPU instruction
   * (ARMv7-M B3.2.20); DSB/ISB so the next instruction sees it. */
  *(volatile uint32_t*)0xE000ED88u |= 0xFu << 20;
  __asm__ volatile("dsb\n\tisb" ::: "memory");
#endif
  const uint32_t* src = &__data_load;
  for (uint32_t* p = &__data_start; p < &__data_end;) *p++ = *src++;
  for (uint32_t* p = &__bss_start; p < &__bss_end;) *p++ = 0;
  for (void (**f)(void) = __init_array_start; f < __init_array_end; ++f) (*f)();
  (void)main();
  for (;;) {
  }
}
