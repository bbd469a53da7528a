# SPDX-License-Identifier: MIT
# Bare-metal example for a Cortex-M0. Build (from the sora checkout):
#   cmake -S examples/bare-metal-m0 -B build-m0 --toolchain $PWD/toolchain/cortex-m0.cmake
#   cmake --build build-m0
#   qemu-system-arm -M microbit -nographic -semihosting-config enable=on,target=native \
#     -kernel build-m0/bare_metal_m0.elf
# For your board: -DEXAMPLE_SIMULATED_GYRO=OFF, your memory map and clock
# (EXAMPLE_FLASH_*/EXAMPLE_RAM_*/EXAMPLE_CORE_CLOCK_HZ), and board_template.c.
cmake_minimum_required(VERSION 3.20)
project(sora_example_bare_metal_m0 C CXX)

set(SORA_DIR ${CMAKE_CURRENT_LIST_DIR}/../.. CACHE PATH "The sora source tree")
# QEMU microbit (nRF51822): 256 KiB flash at 0, 16 KiB RAM at 0x20000000,
# 16 MHz (the defaults of common/example_image.cmake).
include(${CMAKE_CURRENT_LIST_DIR}/../common/example_image.cmake)

if(EXAMPLE_SIMULATED_GYRO)
  set(SORA_BUILD_SIM ON CACHE BOOL "the chip models, for the simulated gyro" FORCE)
endif()
add_subdirectory(${SORA_DIR} sora)

example_image(bare_metal_m0 SOURCES main.cpp LIBS sora::port sora::core)
example_image(bare_metal_m0_isr SOURCES main.cpp LIBS sora::port sora::core
  DEFINES EXAMPLE_DRAIN_IN_ISR=1)
