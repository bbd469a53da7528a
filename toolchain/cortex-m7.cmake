# SPDX-License-Identifier: MIT
# sora — toolchain file for cortex-m7 (GCC arm-none-eabi); see arm-none-eabi.cmake.
set(SORA_CPU "cortex-m7" CACHE STRING "Target core" FORCE)
include("${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi.cmake")
