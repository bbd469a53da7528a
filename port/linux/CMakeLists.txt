# SPDX-License-Identifier: MIT
# Linux user-space adapters (spidev, i2c-dev) and a demo; host only, not
# part of sora::port.
add_library(sora_port_linux STATIC linux_bus.cpp)
target_include_directories(sora_port_linux PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sora_port_linux PUBLIC sora::port PRIVATE sora_warnings)

add_executable(sora_linux_gyro sora_linux_gyro.cpp)
set_target_properties(sora_linux_gyro PROPERTIES OUTPUT_NAME sora-linux-gyro)
target_link_libraries(sora_linux_gyro PRIVATE sora_port_linux sora_warnings)
