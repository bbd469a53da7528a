# SPDX-License-Identifier: MIT
# sora::port — the bus seam (SPI/I2C register transports, the C platform
# header) and the gyro drivers. Same firmware rules as sora::core: no heap,
# no exceptions, no RTTI, no libm, freestanding headers only.
add_library(sora_port STATIC
  src/bus.cpp
  src/gyro.cpp
  src/icm42688.cpp
  src/lsm6dso.cpp
  src/bmi088_gyro.cpp
  src/mpu6xxx.cpp
  src/l3gd20h.cpp
  src/sora_pipeline_c.cpp  # the C pipeline handle, sora/port/sora_pipeline.h
)
add_library(sora::port ALIAS sora_port)
target_include_directories(sora_port PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(sora_port PUBLIC cxx_std_17)
target_compile_options(sora_port PRIVATE -fno-exceptions -fno-rtti)
target_link_libraries(sora_port
  PUBLIC sora::core
  PRIVATE $<BUILD_INTERFACE:sora_warnings>)

# Example platform adapters (host builds only): Linux spidev/i2c-dev and the
# STM32-HAL sketch. Not part of sora::port.
option(SORA_BUILD_PORT_EXAMPLES "Build the port layer's example platform adapters"
  ${SORA_IS_HOST_TOP_LEVEL})
if(SORA_BUILD_PORT_EXAMPLES)
  if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
    add_subdirectory(linux)
  endif()
  add_subdirectory(examples)
endif()
