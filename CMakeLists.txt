# SPDX-License-Identifier: MIT
cmake_minimum_required(VERSION 3.20)
project(sora VERSION 0.1.0 DESCRIPTION "SORA gyroscope integration for microcontrollers" LANGUAGES CXX)

# Tests and host tools only when sora is the top-level project and not being
# cross-compiled (a firmware build links sora::core and nothing else).
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR AND NOT CMAKE_CROSSCOMPILING)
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

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# The warning set the core must build cleanly with (applied to our own
# targets only, never forced on users).
add_library(sora_warnings INTERFACE)
target_compile_options(sora_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Werror)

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

if(SORA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
