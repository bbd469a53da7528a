# SPDX-License-Identifier: MIT
# sora::core — the freestanding, heap-free core. Header templates plus the
# sources below; links with -nostdlib (no libm, no libstdc++ runtime).
add_library(sora_core STATIC
  src/instantiate.cpp
  src/fixed.cpp
  src/sora_c.cpp  # the C API, sora/sora.h
)
add_library(sora::core ALIAS sora_core)
target_include_directories(sora_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(sora_core PUBLIC cxx_std_17)
target_compile_options(sora_core PRIVATE -fno-exceptions -fno-rtti)
target_link_libraries(sora_core PRIVATE $<BUILD_INTERFACE:sora_warnings>)
