# SPDX-License-Identifier: MIT
# sora as a Zephyr module (zephyr/module.yml, options in zephyr/Kconfig):
# one Zephyr library from the same source lists as the CMake build
# (cmake/sora_sources.cmake). Zephyr's own flags apply (it builds without
# exceptions and RTTI by default, as sora requires).
if(CONFIG_SORA)
  set(_sora_root ${CMAKE_CURRENT_LIST_DIR}/..)
  include(${_sora_root}/cmake/sora_sources.cmake)
  include(${_sora_root}/cmake/sora_version.cmake)

  zephyr_library_named(sora)
  list(TRANSFORM SORA_CORE_SOURCES PREPEND ${_sora_root}/lib/ OUTPUT_VARIABLE _sora_core)
  zephyr_library_sources(${_sora_core})
  zephyr_include_directories(${_sora_root}/${SORA_CORE_INCLUDE_DIR})
  if(CONFIG_SORA_PORT)
    list(TRANSFORM SORA_PORT_SOURCES PREPEND ${_sora_root}/port/ OUTPUT_VARIABLE _sora_port)
    zephyr_library_sources(${_sora_port})
    zephyr_include_directories(${_sora_root}/${SORA_PORT_INCLUDE_DIR})
  endif()
  # sora/version.hpp, generated as in the CMake build.
  sora_write_version_header(${CMAKE_CURRENT_BINARY_DIR}/include)
  zephyr_include_directories(${CMAKE_CURRENT_BINARY_DIR}/include)
endif()
