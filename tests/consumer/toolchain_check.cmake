# SPDX-License-Identifier: MIT
# sora — toolchain/arm-none-eabi.cmake's configure errors (tests/consumer/CMakeLists.txt):
#   cmake -DSOURCE_DIR=<sora> -DWORK_DIR=<scratch> -DGENERATOR=<gen> -P toolchain_check.cmake
# Configures a two-line C/C++ project with the toolchain file and checks:
# no SORA_CPU, and an unknown one, stop with an error listing the cores and
# without CMake's follow-on "CMAKE_MAKE_PROGRAM is not set" noise; a valid
# core configures with its -mcpu; a changed SORA_CPU in that build directory
# is an error naming a fresh build directory; the per-core files still work.
# Exits 77 (CTest skip) without arm-none-eabi-gcc, unless CI=true.
cmake_minimum_required(VERSION 3.20)

find_program(_gcc arm-none-eabi-gcc)
if(NOT _gcc)
  message("SKIPPED: arm-none-eabi-gcc not found (apt-get install -y gcc-arm-none-eabi "
          "libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib)")
  if("$ENV{CI}" STREQUAL "true")
    message(FATAL_ERROR "CI=true: the toolchain tests must not be skipped")
  endif()
  cmake_language(EXIT 77)
endif()

set(_tc ${SOURCE_DIR}/toolchain/arm-none-eabi.cmake)
set(_cores "cortex-m0, cortex-m0plus, cortex-m3, cortex-m4f, cortex-m7, cortex-m33")
file(REMOVE_RECURSE ${WORK_DIR})
file(WRITE ${WORK_DIR}/src/CMakeLists.txt
  "cmake_minimum_required(VERSION 3.20)\nproject(toolchain_probe C CXX)\n")

# configure(<build dir> <generator> <expect: ok|fail> <args...>): runs a
# configure; sets _log (stdout + stderr, newlines folded to spaces).
function(configure bin generator expect)
  execute_process(COMMAND ${CMAKE_COMMAND} -S ${WORK_DIR}/src -B ${WORK_DIR}/${bin}
    -G ${generator} ${ARGN} OUTPUT_VARIABLE _out ERROR_VARIABLE _err RESULT_VARIABLE _rc)
  string(REGEX REPLACE "[ \n]+" " " _flat "${_out}${_err}")
  set(_log "${_flat}" PARENT_SCOPE)
  if(expect STREQUAL "ok" AND NOT _rc EQUAL 0)
    message(FATAL_ERROR "configure ${bin} ${ARGN} failed:\n${_out}${_err}")
  elseif(expect STREQUAL "fail" AND _rc EQUAL 0)
    message(FATAL_ERROR "configure ${bin} ${ARGN} succeeded; want an error:\n${_out}")
  endif()
endfunction()

function(expect_in what text)
  string(FIND "${_log}" "${text}" _at)
  if(_at EQUAL -1)
    message(FATAL_ERROR "${what}: the output lacks \"${text}\":\n${_log}")
  endif()
endfunction()
function(expect_not_in what text)
  string(FIND "${_log}" "${text}" _at)
  if(NOT _at EQUAL -1)
    message(FATAL_ERROR "${what}: the output has \"${text}\":\n${_log}")
  endif()
endfunction()

# The noise fix depends on the generator (Ninja runs the make program), so
# the error cases run under every generator at hand.
set(_generators ${GENERATOR})
find_program(_ninja ninja)
if(_ninja AND NOT "Ninja" IN_LIST _generators)
  list(APPEND _generators Ninja)
endif()
if(NOT "Unix Makefiles" IN_LIST _generators)
  list(APPEND _generators "Unix Makefiles")
endif()
set(_i 0)
foreach(_g IN LISTS _generators)
  math(EXPR _i "${_i} + 1")
  configure(missing${_i} ${_g} fail --toolchain ${_tc})
  expect_in("no SORA_CPU (${_g})" "set the target core with -DSORA_CPU=<core>, one of: ${_cores}")
  expect_not_in("no SORA_CPU (${_g})" "CMAKE_MAKE_PROGRAM")
  expect_not_in("no SORA_CPU (${_g})" "CMAKE_CXX_COMPILER not set")
  configure(invalid${_i} ${_g} fail --toolchain ${_tc} -DSORA_CPU=cortex-m9)
  expect_in("SORA_CPU=cortex-m9 (${_g})" "SORA_CPU='cortex-m9' is not one of ${_cores}")
  expect_not_in("SORA_CPU=cortex-m9 (${_g})" "CMAKE_MAKE_PROGRAM")
  expect_not_in("SORA_CPU=cortex-m9 (${_g})" "CMAKE_CXX_COMPILER not set")
  # After the error, the same directory takes a valid core (nothing stale cached).
  configure(missing${_i} ${_g} ok -DSORA_CPU=cortex-m3)
endforeach()

# A valid core, then a changed one in the same directory.
configure(changed ${GENERATOR} ok --toolchain ${_tc} -DSORA_CPU=cortex-m3)
file(STRINGS ${WORK_DIR}/changed/CMakeCache.txt _flags REGEX "^CMAKE_CXX_FLAGS:")
if(NOT _flags MATCHES "-mcpu=cortex-m3 ")
  message(FATAL_ERROR "SORA_CPU=cortex-m3: CMAKE_CXX_FLAGS is '${_flags}'")
endif()
configure(changed ${GENERATOR} ok)  # re-configure, same core: fine
configure(changed ${GENERATOR} fail -DSORA_CPU=cortex-m4f)
expect_in("SORA_CPU changed" "configured for SORA_CPU=cortex-m3, not cortex-m4f: use a fresh build directory")
configure(changed ${GENERATOR} fail)  # the changed value stays refused
expect_in("SORA_CPU changed (again)" "use a fresh build directory")
configure(changed ${GENERATOR} ok -DSORA_CPU=cortex-m3)  # back to its own core

# The per-core files set SORA_CPU themselves.
foreach(_core cortex-m0 cortex-m7)
  configure(${_core} ${GENERATOR} ok --toolchain ${SOURCE_DIR}/toolchain/${_core}.cmake)
  file(STRINGS ${WORK_DIR}/${_core}/CMakeCache.txt _flags REGEX "^CMAKE_CXX_FLAGS:")
  if(NOT _flags MATCHES "-mcpu=${_core} ")
    message(FATAL_ERROR "toolchain/${_core}.cmake: CMAKE_CXX_FLAGS is '${_flags}'")
  endif()
endforeach()
message(STATUS "toolchain checks: ok (generators: ${_generators})")
