# SPDX-License-Identifier: MIT
# sora — the one list of the libraries' source files. lib/CMakeLists.txt and
# port/CMakeLists.txt build from it, so do the Zephyr module
# (zephyr/CMakeLists.txt) and the ESP-IDF component (cmake/esp_idf_component.cmake);
# tests/consumer/check_manifests.py compares library.json and the Arduino
# bundle with it. Paths are relative to lib/ and port/ (target properties keep
# them that way, which the sanitized twins and target/ rely on).
include_guard(GLOBAL)

set(SORA_CORE_SOURCES
  src/instantiate.cpp
  src/fixed.cpp
  src/sora_c.cpp  # the C API, sora/sora.h
)
set(SORA_PORT_SOURCES
  src/bus.cpp
  src/gyro.cpp
  src/icm42688.cpp
  src/lsm6dso.cpp
  src/bmi088_gyro.cpp
  src/mpu6xxx.cpp
  src/l3gd20h.cpp
  src/sora_pipeline_c.cpp  # the C pipeline handle, sora/port/sora_pipeline.h
)
# Public include roots, relative to the repository root.
set(SORA_CORE_INCLUDE_DIR lib/include)
set(SORA_PORT_INCLUDE_DIR port/include)
