# SPDX-License-Identifier: MIT
# sora::core — the freestanding, heap-free core. Header templates plus the
# sources below; links with -nostdlib (no libm, no libstdc++ runtime).
# Sources: SORA_CORE_SOURCES (cmake/sora_sources.cmake).
add_library(sora_core STATIC ${SORA_CORE_SOURCES})
add_library(sora::core ALIAS sora_core)
set_target_properties(sora_core PROPERTIES EXPORT_NAME core)
# The generated sora/version.hpp sits beside the headers in the build tree;
# installed, both are under one include dir.
target_include_directories(sora_core ${SORA_SYSTEM_INCLUDES} PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${SORA_GENERATED_INCLUDE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(sora_core PUBLIC cxx_std_17)
target_compile_options(sora_core PRIVATE -fno-exceptions -fno-rtti ${SORA_WARNING_FLAGS})
