# SPDX-License-Identifier: MIT
# sora — writes an Arduino library (1.5 format) from this tree:
#   cmake -DOUT=<dir> -P cmake/arduino_bundle.cmake
# <dir>/sora/ gets library.properties (arduino/), LICENSE, README.md and src/:
#   src/sora.h          the header a sketch includes (the library's name)
#   src/sora/...        the public headers of lib/include and port/include
#                       (they share the sora/ prefix without overlapping),
#                       plus the generated sora/version.hpp
#   src/sora_core/*.cpp, src/sora_port/*.cpp   the sources of
#                       cmake/sora_sources.cmake
# Arduino compiles src/ recursively with src/ on the include path, so the
# sources' #include "sora/..." resolve as in the CMake build. Zip <dir>/sora
# for "Add .ZIP Library", or copy it into the sketchbook's libraries/.
cmake_minimum_required(VERSION 3.20)
if(NOT OUT)
  message(FATAL_ERROR "arduino_bundle.cmake: pass -DOUT=<output dir>")
endif()
get_filename_component(_root ${CMAKE_CURRENT_LIST_DIR}/.. ABSOLUTE)
include(${_root}/cmake/sora_sources.cmake)
include(${_root}/cmake/sora_version.cmake)

set(_bundle ${OUT}/sora)
file(REMOVE_RECURSE ${_bundle})
file(MAKE_DIRECTORY ${_bundle}/src)
file(COPY ${_root}/arduino/library.properties ${_root}/LICENSE ${_root}/README.md
  DESTINATION ${_bundle})
foreach(_dir IN ITEMS ${SORA_CORE_INCLUDE_DIR} ${SORA_PORT_INCLUDE_DIR})
  file(COPY ${_root}/${_dir}/sora DESTINATION ${_bundle}/src
    FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h")
endforeach()
sora_write_version_header(${_bundle}/src)
# Arduino finds a library by the headers at the top of its src/ (a sketch's
# #include <sora.h>), then puts src/ on the include path for the rest.
file(WRITE ${_bundle}/src/sora.h "// SPDX-License-Identifier: MIT
// sora for Arduino: the floating-point core and the fixed-point integrator.
// Written by cmake/arduino_bundle.cmake; the other headers are under sora/.
#pragma once
#include \"sora/sora.hpp\"
#include \"sora/fixed/integrator_fixed.hpp\"
")
foreach(_part IN ITEMS core port)
  string(TOUPPER ${_part} _upper)
  set(_base lib)
  if(_part STREQUAL "port")
    set(_base port)
  endif()
  foreach(_src IN LISTS SORA_${_upper}_SOURCES)
    file(COPY ${_root}/${_base}/${_src} DESTINATION ${_bundle}/src/sora_${_part})
  endforeach()
endforeach()
message(STATUS "Arduino library written to ${_bundle}")
