# SPDX-License-Identifier: MIT
# sora — toolchain file for cortex-m0plus (GCC arm-none-eabi); see arm-none-eabi.cmake.
set(SORA_CPU "cortex-m0plus" CACHE STRING "Target core" FORCE)
include("${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi.cmake")
