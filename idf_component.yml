# SPDX-License-Identifier: MIT
# ESP-IDF component manifest (the component's CMake is the top-level
# CMakeLists.txt, which hands over to cmake/esp_idf_component.cmake).
version: "0.1.0"
description: "SORA gyroscope integration: rotation-vector step for 3-axis MEMS gyros (float, double, fixed point) and gyro drivers"
license: "MIT"
dependencies:
  idf: ">=5.0"
# The component needs lib/ and port/ (and cmake/ for the source lists); the
# simulator, tests, tools and target images stay out of the upload.
files:
  exclude:
    - "host_sim/**/*"
    - "tests/**/*"
    - "tools/**/*"
    - "target/**/*"
    - "toolchain/**/*"
    - "build*/**/*"
