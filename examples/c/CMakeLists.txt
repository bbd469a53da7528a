# SPDX-License-Identifier: MIT
# C example through the C API. On a PC (virtual time, simulated chip):
#   cmake -S examples/c -B build-c && cmake --build build-c && build-c/sora_c_example
# On a Cortex-M0 in QEMU (microbit):
#   cmake -S examples/c -B build-c-m0 --toolchain $PWD/toolchain/cortex-m0.cmake
#   cmake --build build-c-m0
#   qemu-system-arm -M microbit -nographic -semihosting-config enable=on,target=native \
#     -kernel build-c-m0/sora_c_example.elf
cmake_minimum_required(VERSION 3.20)
project(sora_example_c C CXX)

set(SORA_DIR ${CMAKE_CURRENT_LIST_DIR}/../.. CACHE PATH "The sora source tree")
set(_common ${CMAKE_CURRENT_LIST_DIR}/../common)

if(CMAKE_CROSSCOMPILING)
  include(${_common}/example_image.cmake)
  if(EXAMPLE_SIMULATED_GYRO)
    set(SORA_BUILD_SIM ON CACHE BOOL "the chip models, for the simulated gyro" FORCE)
  endif()
  add_subdirectory(${SORA_DIR} sora)
  example_image(sora_c_example SOURCES main.c LIBS sora::port sora::core)
else()
  set(SORA_BUILD_SIM ON CACHE BOOL "the chip models, for the simulated gyro" FORCE)
  add_subdirectory(${SORA_DIR} sora)
  add_executable(sora_c_example main.c ${_common}/board_host_sim.c ${_common}/sim_gyro.cpp
    ${_common}/console.c)
  set_target_properties(sora_c_example PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)
  target_include_directories(sora_c_example PRIVATE ${_common})
  target_compile_definitions(sora_c_example PRIVATE EXAMPLE_SIMULATED_GYRO=1)
  target_link_libraries(sora_c_example PRIVATE sora::port sora::host_sim sora::core sora_warnings)
endif()
