# SPDX-License-Identifier: MIT
# Included by app/CMakeLists.txt (SORA_CONSUME=esp-idf): a stand-in for
# ESP-IDF's idf_component_register() with its effect on a host build, then
# sora's top-level directory processed as IDF processes a component
# (ESP_PLATFORM set; see cmake/esp_idf_component.cmake). IDF's early,
# script-mode pass over the same file is run by run_consumer.cmake.
set(ESP_PLATFORM 1)
macro(idf_component_register)
  cmake_parse_arguments(_idf "" "" "SRCS;INCLUDE_DIRS;REQUIRES;PRIV_REQUIRES" ${ARGN})
  set(COMPONENT_LIB __idf_sora)
  add_library(${COMPONENT_LIB} STATIC ${_idf_SRCS})
  foreach(_dir IN LISTS _idf_INCLUDE_DIRS)
    get_filename_component(_abs ${_dir} ABSOLUTE BASE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
    if(NOT IS_DIRECTORY ${_abs})
      message(FATAL_ERROR "idf_component_register: INCLUDE_DIRS ${_dir} does not exist")
    endif()
    target_include_directories(${COMPONENT_LIB} PUBLIC ${_abs})
  endforeach()
  # IDF builds C++ without exceptions and RTTI unless configured otherwise.
  target_compile_options(${COMPONENT_LIB} PRIVATE -fno-exceptions -fno-rtti)
endmacro()
add_subdirectory(${SORA_SOURCE_DIR} sora_component)
if(NOT TARGET __idf_sora)
  message(FATAL_ERROR "sora's CMakeLists.txt registered no ESP-IDF component")
endif()
set(SORA_APP_LIBS __idf_sora)
