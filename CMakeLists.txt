# SPDX-License-Identifier: MIT
cmake_minimum_required(VERSION 3.20)

# Inside an ESP-IDF build this directory is a component, not a project: IDF
# sets ESP_PLATFORM and expects idf_component_register() (idf_component.yml).
if(ESP_PLATFORM)
  include(${CMAKE_CURRENT_LIST_DIR}/cmake/esp_idf_component.cmake)
  return()
endif()

include(${CMAKE_CURRENT_LIST_DIR}/cmake/sora_version.cmake)
project(sora VERSION ${SORA_VERSION} DESCRIPTION "SORA gyroscope integration for microcontrollers"
  LANGUAGES CXX)

# Top level or a guest in someone else's build (add_subdirectory,
# FetchContent)? PROJECT_IS_TOP_LEVEL needs CMake 3.21; this comparison is the
# same test on 3.20. As a guest, sora touches nothing of its host's: no build
# type, no -Werror, no tests, and its include dirs are SYSTEM for the host.
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(SORA_IS_TOP_LEVEL ON)
else()
  set(SORA_IS_TOP_LEVEL OFF)
endif()
# Tests and host tools only when sora is the top-level project and not being
# cross-compiled (a firmware build links sora::core and nothing else).
if(SORA_IS_TOP_LEVEL AND NOT CMAKE_CROSSCOMPILING)
  set(SORA_IS_HOST_TOP_LEVEL ON)
else()
  set(SORA_IS_HOST_TOP_LEVEL OFF)
endif()

option(SORA_BUILD_TESTS "Build the GoogleTest host tests" ${SORA_IS_HOST_TOP_LEVEL})
option(SORA_BUILD_TOOLS "Build the host tools (sora-verify, ...)" ${SORA_IS_HOST_TOP_LEVEL})
option(SORA_BUILD_SIM "Build sora::host_sim (motion generators, gyro model, accuracy harness)"
  ${SORA_IS_HOST_TOP_LEVEL})
option(SORA_SANITIZER_TESTS "Also build every test under ASan+UBSan" ON)
option(SORA_BUILD_TARGET_IMAGES
  "Cross builds only: also build the QEMU test, link-check and benchmark images (target/)" OFF)
option(SORA_WERROR "Treat warnings in sora's own sources as errors" ${SORA_IS_TOP_LEVEL})
option(SORA_INSTALL "Generate sora's install rules (cmake --install)" ${SORA_IS_TOP_LEVEL})

# Directory scope: these reach sora's own targets only, not a host project's.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

# Release by default for our own builds; a host project's build type (or its
# choice of none) is its own business, so never touch its cache.
if(SORA_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# A host project's targets see our headers as system headers, so its own
# stricter warning flags do not fire inside them. Our own build keeps them
# ordinary so our warnings do (tests/consumer checks the headers alone).
if(SORA_IS_TOP_LEVEL)
  set(SORA_SYSTEM_INCLUDES "")
else()
  set(SORA_SYSTEM_INCLUDES SYSTEM)
endif()

# The warning set the core must build cleanly with (applied to our own
# targets only, never forced on users). The installed libraries take the
# flags as PRIVATE options, not by linking sora_warnings, so the exported
# link interface names no build-only target.
set(SORA_WARNING_FLAGS -Wall -Wextra -Wpedantic -Wconversion -Wshadow)
if(SORA_WERROR)
  list(APPEND SORA_WARNING_FLAGS -Werror)
endif()
add_library(sora_warnings INTERFACE)
target_compile_options(sora_warnings INTERFACE ${SORA_WARNING_FLAGS})

# sora/version.hpp from project(VERSION), into the build tree (and installed).
set(SORA_GENERATED_INCLUDE_DIR ${PROJECT_BINARY_DIR}/include)
sora_write_version_header(${SORA_GENERATED_INCLUDE_DIR})

include(GNUInstallDirs)  # CMAKE_INSTALL_INCLUDEDIR for the targets' install interface
include(cmake/sora_sources.cmake)
add_subdirectory(lib)
add_subdirectory(port)

if(CMAKE_CROSSCOMPILING AND SORA_BUILD_TARGET_IMAGES)
  add_subdirectory(target)
endif()

# Tools and tests use the simulator, so they bring it in whatever the option;
# a cross build with target images needs its heap-free part (the chip models)
# for the firmware-path image.
if(SORA_BUILD_SIM OR SORA_BUILD_TOOLS OR SORA_BUILD_TESTS OR
   (CMAKE_CROSSCOMPILING AND SORA_BUILD_TARGET_IMAGES))
  add_subdirectory(host_sim)
endif()

if(SORA_BUILD_TOOLS)
  add_subdirectory(tools)
endif()

if(SORA_INSTALL)
  include(cmake/sora_install.cmake)
endif()

if(SORA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  # Packaging, guest-build, header and manifest checks (CTest label consumer).
  add_subdirectory(tests/consumer)
endif()
