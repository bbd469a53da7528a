# SPDX-License-Identifier: MIT
# sora::port — the bus seam (SPI/I2C register transports, the C platform
# header) and the gyro drivers. Same firmware rules as sora::core: no heap,
# no exceptions, no RTTI, no libm, freestanding headers only.
# Sources: SORA_PORT_SOURCES (cmake/sora_sources.cmake).
add_library(sora_port STATIC ${SORA_PORT_SOURCES})
add_library(sora::port ALIAS sora_port)
set_target_properties(sora_port PROPERTIES EXPORT_NAME port)
target_include_directories(sora_port ${SORA_SYSTEM_INCLUDES} PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(sora_port PUBLIC cxx_std_17)
target_compile_options(sora_port PRIVATE -fno-exceptions -fno-rtti ${SORA_WARNING_FLAGS})
target_link_libraries(sora_port PUBLIC sora::core)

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
