# SPDX-License-Identifier: MIT
# sora — every public header compiles alone (tests/consumer/CMakeLists.txt):
#   cmake -DMODE=<strict|cxx14> -DCXX=<c++ compiler> -DCC=<c compiler>
#         -DHEADER_ROOTS=<dir;dir...> -DINCLUDE_DIRS=<dir;dir...>
#         -DWORK_DIR=<scratch> -P header_check.cmake
# strict: each header (*.hpp, *.h) under HEADER_ROOTS, included alone, passes
#   a careful consumer's C++17 warning set with -Werror; each C header (*.h)
#   also as C99.
# cxx14: each C++ header (*.hpp) included alone under -std=c++14 fails, and
#   says "sora needs C++17" (not some template error deep inside).
# Every header is tried, then all failures are listed.
cmake_minimum_required(VERSION 3.20)

set(_cxx_strict -std=c++17 -Wall -Wextra -Wconversion -Wsign-conversion -Wfloat-equal -Wshadow
  -Wold-style-cast -Wpedantic -Werror)
# -Wold-style-cast is C++ only (GCC warns that it does not apply to C).
set(_c_strict -std=c99 -Wall -Wextra -Wconversion -Wsign-conversion -Wfloat-equal -Wshadow
  -Wpedantic -Werror)
set(_includes "")
foreach(_dir IN LISTS INCLUDE_DIRS)
  list(APPEND _includes -I${_dir})
endforeach()
file(MAKE_DIRECTORY ${WORK_DIR})

set(_failures "")
set(_checks 0)
# try(<label> <source file> <compiler and flags...>): compiles the file with
# -fsyntax-only; sets _rc and _err in the caller.
macro(try label src)
  execute_process(COMMAND ${ARGN} ${_includes} -fsyntax-only ${src}
    OUTPUT_VARIABLE _out ERROR_VARIABLE _err RESULT_VARIABLE _rc)
  math(EXPR _checks "${_checks} + 1")
endmacro()

foreach(_root IN LISTS HEADER_ROOTS)
  file(GLOB_RECURSE _headers RELATIVE ${_root} ${_root}/*.hpp ${_root}/*.h)
  list(SORT _headers)
  foreach(_h IN LISTS _headers)
    string(MAKE_C_IDENTIFIER "${_h}" _id)
    if(MODE STREQUAL "strict")
      file(WRITE ${WORK_DIR}/${_id}.cpp "#include \"${_h}\"\n")
      try("${_h} (C++17)" ${WORK_DIR}/${_id}.cpp ${CXX} ${_cxx_strict})
      if(NOT _rc EQUAL 0)
        list(APPEND _failures "${_h} (C++17 strict)")
        message("---- ${_h} (C++17 strict):\n${_err}")
      endif()
      if(_h MATCHES "\\.h$")
        file(WRITE ${WORK_DIR}/${_id}.c "#include \"${_h}\"\n")
        try("${_h} (C99)" ${WORK_DIR}/${_id}.c ${CC} ${_c_strict})
        if(NOT _rc EQUAL 0)
          list(APPEND _failures "${_h} (C99 strict)")
          message("---- ${_h} (C99 strict):\n${_err}")
        endif()
      endif()
    elseif(MODE STREQUAL "cxx14")
      if(NOT _h MATCHES "\\.hpp$")
        continue()
      endif()
      file(WRITE ${WORK_DIR}/${_id}.cpp "#include \"${_h}\"\n")
      try("${_h} (C++14)" ${WORK_DIR}/${_id}.cpp ${CXX} -std=c++14)
      if(_rc EQUAL 0)
        list(APPEND _failures "${_h} (compiles as C++14)")
      elseif(NOT _err MATCHES "sora needs C\\+\\+17")
        list(APPEND _failures "${_h} (fails as C++14 without \"sora needs C++17\")")
      endif()
    else()
      message(FATAL_ERROR "header_check.cmake: MODE='${MODE}'")
    endif()
  endforeach()
endforeach()

list(LENGTH _failures _n)
if(_checks EQUAL 0)
  message(FATAL_ERROR "header check ${MODE}: no headers found under ${HEADER_ROOTS}")
endif()
if(_n GREATER 0)
  list(JOIN _failures "\n  " _list)
  message(FATAL_ERROR "header check ${MODE}: ${_n} of ${_checks} failed:\n  ${_list}")
endif()
message(STATUS "header check ${MODE}: all ${_checks} passed")
