# SPDX-License-Identifier: MIT
# sora — one consumer test (CTest label consumer; tests/consumer/CMakeLists.txt):
#   cmake -DMODE=<package|pkgconfig|subdirectory|fetch|zephyr|esp-idf|arduino|platformio> -DSOURCE_DIR=<sora>
#         -DBINARY_DIR=<sora's build> -DWORK_DIR=<scratch> -DGENERATOR=<gen>
#         -DCXX=<compiler> -DVERSION=<x.y.z> -P run_consumer.cmake
# Builds tests/consumer/app (main.cpp) against sora the way MODE says, then
# runs it. package and pkgconfig install sora's build (BINARY_DIR, already
# built by the test run's build) into a scratch prefix first.
cmake_minimum_required(VERSION 3.20)

set(_app ${SOURCE_DIR}/tests/consumer/app)
# pkg-config hands out plain -I flags (its convention), so this consumer uses
# a common warning set; the strict set on every header alone is
# sora.header_check, and the CMake consumers use it with SYSTEM include dirs.
set(_flags -std=c++17 -Wall -Wextra -Werror)

# run(<what> <command...>): runs a command, stops the test when it fails.
function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "consumer ${MODE}: ${what} failed (${rc}): ${ARGN}")
  endif()
endfunction()

# cache_value(<build dir> <name> <out var>): a consumer cache entry ("" if unset).
function(cache_value dir name out)
  file(STRINGS ${dir}/CMakeCache.txt _line REGEX "^${name}:[A-Z]+=")
  string(REGEX REPLACE "^${name}:[A-Z]+=" "" _value "${_line}")
  set(${out} "${_value}" PARENT_SCOPE)
endfunction()

# configure_build_run(<extra configure args...>)
function(configure_build_run)
  set(_bin ${WORK_DIR}/consumer-build)
  run("configure" ${CMAKE_COMMAND} -S ${_app} -B ${_bin} -G ${GENERATOR}
    -DCMAKE_CXX_COMPILER=${CXX} ${ARGN})
  # The consumer sets no build type, and sora (a guest) must not either.
  cache_value(${_bin} CMAKE_BUILD_TYPE _build_type)
  if(NOT _build_type STREQUAL "")
    message(FATAL_ERROR "consumer ${MODE}: CMAKE_BUILD_TYPE='${_build_type}' in the consumer's "
                        "cache; sora must not set a build type for its host project")
  endif()
  if(MODE STREQUAL "subdirectory" OR MODE STREQUAL "fetch")
    foreach(_option SORA_WERROR SORA_BUILD_TESTS SORA_BUILD_TOOLS SORA_INSTALL)
      cache_value(${_bin} ${_option} _value)
      if(NOT _value STREQUAL "OFF")
        message(FATAL_ERROR "consumer ${MODE}: ${_option}='${_value}', want OFF for a guest")
      endif()
    endforeach()
  endif()
  run("build" ${CMAKE_COMMAND} --build ${_bin} --target consumer -j2)
  run("run" ${_bin}/consumer)
endfunction()

file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})

if(MODE STREQUAL "package" OR MODE STREQUAL "pkgconfig")
  set(_prefix ${WORK_DIR}/prefix)
  run("install" ${CMAKE_COMMAND} --install ${BINARY_DIR} --prefix ${_prefix})
  foreach(_file include/sora/version.hpp include/sora/integrator.hpp include/sora/port/sora_port.h)
    if(NOT EXISTS ${_prefix}/${_file})
      message(FATAL_ERROR "consumer ${MODE}: ${_file} not installed")
    endif()
  endforeach()
endif()

if(MODE STREQUAL "package")
  configure_build_run(-DSORA_CONSUME=package -DCMAKE_PREFIX_PATH=${_prefix})
  # SameMajorVersion: a request for a later major version must fail.
  set(_probe ${WORK_DIR}/probe)
  file(WRITE ${_probe}/CMakeLists.txt "cmake_minimum_required(VERSION 3.20)\n"
    "project(probe LANGUAGES NONE)\nfind_package(sora 1.0 CONFIG QUIET)\n"
    "if(sora_FOUND)\n  message(FATAL_ERROR \"sora 1.0 accepted\")\nendif()\n")
  run("find_package(sora 1.0) rejected" ${CMAKE_COMMAND} -S ${_probe} -B ${_probe}/build
    -DCMAKE_PREFIX_PATH=${_prefix})
elseif(MODE STREQUAL "pkgconfig")
  find_program(_pkg_config pkg-config)
  if(NOT _pkg_config)
    message("SKIPPED: pkg-config not found (apt-get install -y pkg-config)")
    if("$ENV{CI}" STREQUAL "true")
      message(FATAL_ERROR "CI=true: the pkg-config consumer test must not be skipped")
    endif()
    cmake_language(EXIT 77)
  endif()
  file(GLOB_RECURSE _pc ${_prefix}/sora.pc)
  if(NOT _pc)
    message(FATAL_ERROR "consumer pkgconfig: no sora.pc installed under ${_prefix}")
  endif()
  get_filename_component(_pcdir ${_pc} DIRECTORY)
  set(ENV{PKG_CONFIG_PATH} ${_pcdir})
  execute_process(COMMAND ${_pkg_config} --modversion sora OUTPUT_VARIABLE _v
    OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0 OR NOT _v STREQUAL VERSION)
    message(FATAL_ERROR "consumer pkgconfig: pkg-config --modversion sora gave '${_v}', "
                        "want ${VERSION}")
  endif()
  foreach(_what cflags libs)
    execute_process(COMMAND ${_pkg_config} --${_what} sora OUTPUT_VARIABLE _out
      OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE rc)
    if(NOT rc EQUAL 0)
      message(FATAL_ERROR "consumer pkgconfig: pkg-config --${_what} sora failed")
    endif()
    separate_arguments(_${_what} UNIX_COMMAND "${_out}")
  endforeach()
  message(STATUS "pkg-config: ${_cflags} ${_libs}")
  run("compile and link" ${CXX} ${_flags} ${_cflags} ${_app}/main.cpp -o ${WORK_DIR}/consumer
    ${_libs})
  run("run" ${WORK_DIR}/consumer)
elseif(MODE STREQUAL "subdirectory")
  configure_build_run(-DSORA_CONSUME=subdirectory -DSORA_SOURCE_DIR=${SOURCE_DIR})
elseif(MODE STREQUAL "fetch")
  # FetchContent clones the repository's committed HEAD over file:// (what a
  # consumer gets from a Git URL); uncommitted changes are not in it.
  find_program(_git git)
  if(_git)
    execute_process(COMMAND ${_git} -C ${SOURCE_DIR} rev-parse HEAD OUTPUT_VARIABLE _head
      OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE rc ERROR_QUIET)
  endif()
  if(NOT _git OR NOT rc EQUAL 0)
    message("SKIPPED: ${SOURCE_DIR} is not a Git checkout (or git is missing)")
    if("$ENV{CI}" STREQUAL "true")
      message(FATAL_ERROR "CI=true: the FetchContent consumer test must not be skipped")
    endif()
    cmake_language(EXIT 77)
  endif()
  configure_build_run(-DSORA_CONSUME=fetch -DSORA_GIT_REPOSITORY=file://${SOURCE_DIR}
    -DSORA_GIT_TAG=${_head})
elseif(MODE STREQUAL "zephyr")
  configure_build_run(-DSORA_CONSUME=zephyr -DSORA_SOURCE_DIR=${SOURCE_DIR})
elseif(MODE STREQUAL "esp-idf")
  # IDF's first pass: the component's CMakeLists.txt in script mode, with
  # CMAKE_BUILD_EARLY_EXPANSION set, to collect its requirements.
  file(WRITE ${WORK_DIR}/early.cmake
    "set(ESP_PLATFORM 1)\nset(CMAKE_BUILD_EARLY_EXPANSION 1)\n"
    "macro(idf_component_register)\n  set(_sora_registered 1)\nendmacro()\n"
    "include(${SOURCE_DIR}/CMakeLists.txt)\n"
    "if(NOT _sora_registered)\n  message(FATAL_ERROR \"no idf_component_register\")\nendif()\n")
  run("IDF early expansion" ${CMAKE_COMMAND} -P ${WORK_DIR}/early.cmake)
  configure_build_run(-DSORA_CONSUME=esp-idf -DSORA_SOURCE_DIR=${SOURCE_DIR})
elseif(MODE STREQUAL "arduino")
  # The bundle as Arduino builds it: every src/**/*.cpp with src/ on the
  # include path, linked with the sketch (here main.cpp).
  run("write the bundle" ${CMAKE_COMMAND} -DOUT=${WORK_DIR} -P ${SOURCE_DIR}/cmake/arduino_bundle.cmake)
  file(GLOB_RECURSE _sources ${WORK_DIR}/sora/src/*.cpp)
  run("compile and link" ${CXX} ${_flags} -fno-exceptions -fno-rtti -I${WORK_DIR}/sora/src
    ${_app}/main.cpp ${_sources} -o ${WORK_DIR}/consumer)
  run("run" ${WORK_DIR}/consumer)
elseif(MODE STREQUAL "platformio")
  # library.json as PlatformIO reads it: srcDir, the srcFilter's files,
  # includeDir and the -I flags (exported to the project). sora/version.hpp
  # is CMake-generated; PlatformIO builds get it from this step's stand-in.
  file(READ ${SOURCE_DIR}/library.json _json)
  string(JSON _src_dir GET "${_json}" build srcDir)
  string(JSON _include_dir GET "${_json}" build includeDir)
  set(_cmd ${CXX} ${_flags} -fno-exceptions -fno-rtti -I${SOURCE_DIR}/${_include_dir})
  string(JSON _n LENGTH "${_json}" build flags)
  math(EXPR _last "${_n} - 1")
  foreach(_i RANGE ${_last})
    string(JSON _flag GET "${_json}" build flags ${_i})
    if(_flag MATCHES "^-I *(.+)$")
      list(APPEND _cmd -I${SOURCE_DIR}/${_src_dir}/${CMAKE_MATCH_1})
    endif()
  endforeach()
  string(JSON _n LENGTH "${_json}" build srcFilter)
  math(EXPR _last "${_n} - 1")
  foreach(_i RANGE ${_last})
    string(JSON _filter GET "${_json}" build srcFilter ${_i})
    if(_filter MATCHES "^\\+<(.+)>$")
      list(APPEND _cmd ${SOURCE_DIR}/${_src_dir}/${CMAKE_MATCH_1})
    endif()
  endforeach()
  include(${SOURCE_DIR}/cmake/sora_version.cmake)
  sora_write_version_header(${WORK_DIR}/include)
  run("compile and link" ${_cmd} -I${WORK_DIR}/include ${_app}/main.cpp -o ${WORK_DIR}/consumer)
  run("run" ${WORK_DIR}/consumer)
else()
  message(FATAL_ERROR "run_consumer.cmake: MODE='${MODE}'")
endif()
message(STATUS "consumer ${MODE}: ok")
