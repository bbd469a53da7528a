# SPDX-License-Identifier: MIT
# sora as an ESP-IDF component (idf_component.yml): included by the top-level
# CMakeLists.txt when ESP-IDF processes this directory (ESP_PLATFORM set).
# One component library from the same source lists as the CMake build
# (cmake/sora_sources.cmake); IDF's own flags apply.
set(_sora_root ${CMAKE_CURRENT_LIST_DIR}/..)
include(${_sora_root}/cmake/sora_sources.cmake)
include(${_sora_root}/cmake/sora_version.cmake)
list(TRANSFORM SORA_CORE_SOURCES PREPEND lib/ OUTPUT_VARIABLE _sora_core)
list(TRANSFORM SORA_PORT_SOURCES PREPEND port/ OUTPUT_VARIABLE _sora_port)

idf_component_register(
  SRCS ${_sora_core} ${_sora_port}
  INCLUDE_DIRS ${SORA_CORE_INCLUDE_DIR} ${SORA_PORT_INCLUDE_DIR})

# IDF runs this file once early, in script mode, only to collect
# requirements; there is no component library then.
if(NOT CMAKE_BUILD_EARLY_EXPANSION)
  # sora/version.hpp, generated as in the CMake build.
  sora_write_version_header(${CMAKE_CURRENT_BINARY_DIR}/include)
  target_include_directories(${COMPONENT_LIB} PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/include)
  # C++17 whatever the IDF version's default (IDF 5 defaults to gnu++2b).
  target_compile_features(${COMPONENT_LIB} PUBLIC cxx_std_17)
endif()
