# SPDX-License-Identifier: MIT
# sora — the version, in one place: project(VERSION) in the top-level
# CMakeLists.txt, the Zephyr module and the ESP-IDF component read it here.
# library.json, idf_component.yml and arduino/library.properties repeat it as
# literals (their formats cannot include a file); the consumer.manifests test
# fails when one of them differs.
include_guard(GLOBAL)
set(SORA_VERSION 0.1.0)

# sora_write_version_header(<include dir>): writes <include dir>/sora/version.hpp
# from cmake/version.hpp.in for SORA_VERSION.
function(sora_write_version_header dir)
  string(REPLACE "." ";" _parts "${SORA_VERSION}")
  list(GET _parts 0 PROJECT_VERSION_MAJOR)
  list(GET _parts 1 PROJECT_VERSION_MINOR)
  list(GET _parts 2 PROJECT_VERSION_PATCH)
  set(PROJECT_VERSION ${SORA_VERSION})
  configure_file(${CMAKE_CURRENT_FUNCTION_LIST_DIR}/version.hpp.in ${dir}/sora/version.hpp @ONLY)
endfunction()
