# SPDX-License-Identifier: MIT
# Bare-metal example for a Cortex-M4F. Build (from the sora checkout):
#   cmake -S examples/bare-metal-m4f -B build-m4f --toolchain $PWD/toolchain/cortex-m4f.cmake
#   cmake --build build-m4f
#   qemu-system-arm -M mps2-an386 -nographic -semihosting-config enable=on,target=native \
#     -kernel build-m4f/bare_metal_m4f.elf
# For your board: -DEXAMPLE_SIMULATED_GYRO=OFF, your memory map and clock
# (EXAMPLE_FLASH_*/EXAMPLE_RAM_*/EXAMPLE_CORE_CLOCK_HZ), and board_template.c.
cmake_minimum_required(VERSION 3.20)
project(sora_example_bare_metal_m4f C CXX)

set(SORA_DIR ${CMAKE_CURRENT_LIST_DIR}/../.. CACHE PATH "The sora source tree")
# QEMU mps2-an386: 4 MiB SSRAM at 0 as flash, RAM at 0x20000000, 25 MHz.
set(EXAMPLE_FLASH_SIZE "4M" CACHE STRING "Flash size")
set(EXAMPLE_RAM_SIZE "64K" CACHE STRING "RAM size")
set(EXAMPLE_CORE_CLOCK_HZ "25000000" CACHE STRING "Core clock SysTick counts, Hz")
include(${CMAKE_CURRENT_LIST_DIR}/../common/example_image.cmake)

if(EXAMPLE_SIMULATED_GYRO)
  set(SORA_BUILD_SIM ON CACHE BOOL "the chip models, for the simulated gyro" FORCE)
endif()
add_subdirectory(${SORA_DIR} sora)

example_image(bare_metal_m4f SOURCES main.cpp LIBS sora::port sora::core)
example_image(bare_metal_m4f_isr SOURCES main.cpp LIBS sora::port sora::core
  DEFINES EXAMPLE_DRAIN_IN_ISR=1)
