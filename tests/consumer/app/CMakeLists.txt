# SPDX-License-Identifier: MIT
# A consumer project of sora, configured by tests/consumer/run_consumer.cmake.
# SORA_CONSUME picks how it gets sora:
#   package      find_package(sora 0.1 CONFIG REQUIRED) (CMAKE_PREFIX_PATH)
#   subdirectory add_subdirectory(${SORA_SOURCE_DIR})
#   fetch        FetchContent from ${SORA_GIT_REPOSITORY} at ${SORA_GIT_TAG}
#   zephyr       the Zephyr module, with stand-ins for Zephyr's functions
#   esp-idf      the ESP-IDF component, with a stand-in idf_component_register
# It sets no build type: sora must not set one for it either.
cmake_minimum_required(VERSION 3.20)
project(sora_consumer LANGUAGES CXX)

if(SORA_CONSUME STREQUAL "package")
  find_package(sora 0.1 CONFIG REQUIRED)
elseif(SORA_CONSUME STREQUAL "subdirectory")
  add_subdirectory(${SORA_SOURCE_DIR} sora)
elseif(SORA_CONSUME STREQUAL "fetch")
  include(FetchContent)
  FetchContent_Declare(sora GIT_REPOSITORY ${SORA_GIT_REPOSITORY} GIT_TAG ${SORA_GIT_TAG})
  FetchContent_MakeAvailable(sora)
elseif(SORA_CONSUME STREQUAL "zephyr")
  include(${CMAKE_CURRENT_LIST_DIR}/../emulate_zephyr.cmake)
elseif(SORA_CONSUME STREQUAL "esp-idf")
  include(${CMAKE_CURRENT_LIST_DIR}/../emulate_esp_idf.cmake)
else()
  message(FATAL_ERROR "SORA_CONSUME='${SORA_CONSUME}': package, subdirectory, fetch, zephyr "
                      "or esp-idf")
endif()

if(NOT SORA_APP_LIBS)  # the CMake ways: sora's own targets
  foreach(_t IN ITEMS sora::core sora::port)
    if(NOT TARGET ${_t})
      message(FATAL_ERROR "${_t} is not defined")
    endif()
  endforeach()
  set(SORA_APP_LIBS sora::port sora::core)
endif()

add_executable(consumer main.cpp)
set_target_properties(consumer PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON
  CXX_EXTENSIONS OFF)
if(SORA_CONSUME STREQUAL "zephyr" OR SORA_CONSUME STREQUAL "esp-idf")
  # Zephyr and ESP-IDF hand include dirs out as plain -I (their convention):
  # a common warning set. The strict set on every header alone is the
  # consumer.headers_strict test.
  target_compile_options(consumer PRIVATE -Wall -Wextra -Werror)
else()
  # The strict set a careful firmware project uses, on its own code only;
  # sora's headers must not trip it (they are SYSTEM for CMake consumers).
  target_compile_options(consumer PRIVATE -Wall -Wextra -Wconversion -Wsign-conversion
    -Wfloat-equal -Wshadow -Wold-style-cast -Wpedantic -Werror)
endif()
target_link_libraries(consumer PRIVATE ${SORA_APP_LIBS})
