# SPDX-License-Identifier: MIT
# The STM32-HAL sketch, compiled (not linked) against a stub of the HAL's
# declarations, with the firmware flags.
add_library(sora_stm32_hal_sketch OBJECT stm32_hal/stm32_hal_sketch.cpp)
target_include_directories(sora_stm32_hal_sketch PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/stm32_hal)
target_compile_options(sora_stm32_hal_sketch PRIVATE -fno-exceptions -fno-rtti)
target_link_libraries(sora_stm32_hal_sketch PRIVATE sora::port sora_warnings)
