# SPDX-License-Identifier: MIT
# Linux example: builds sora-linux-gyro (port/linux/) as a project that
# uses sora from outside, for a Raspberry Pi-class board with the gyro on
# spidev or i2c-dev:
#   cmake -S examples/linux -B build-linux && cmake --build build-linux --target sora_linux_gyro
#   build-linux/sora/port/linux/sora-linux-gyro icm42688 spi /dev/spidev0.0
cmake_minimum_required(VERSION 3.20)
project(sora_example_linux CXX)

if(NOT CMAKE_SYSTEM_NAME STREQUAL "Linux")
  message(FATAL_ERROR "examples/linux needs Linux (spidev, i2c-dev)")
endif()
set(SORA_DIR ${CMAKE_CURRENT_LIST_DIR}/../.. CACHE PATH "The sora source tree")
# port/linux is one of sora's port examples: on when sora is the top-level
# project, so asked for here.
set(SORA_BUILD_PORT_EXAMPLES ON CACHE BOOL "Build port/linux (sora-linux-gyro)" FORCE)
add_subdirectory(${SORA_DIR} sora)
