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
)
add_library(sora::port ALIAS sora_port)
target_include_directories(sora_port PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(sora_port PUBLIC cxx_std_17)
target_compile_options(sora_port PRIVATE -fno-exceptions -fno-rtti)
target_link_libraries(sora_port
  PUBLIC sora::core
  PRIVATE $<BUILD_INTERFACE:sora_warnings>)
