# SPDX-License-Identifier: MIT
# sora — the API reference builds without a warning (CTest consumer.doxygen):
#   cmake -DDOXYGEN=<doxygen> -DSOURCE_DIR=<sora> -DOUT=<dir> -DEXTRA_INPUT=<dir>
#         -P doxygen_check.cmake
# Runs the repository's Doxyfile with the output (and doxygen's warning log)
# in OUT and EXTRA_INPUT (the generated headers) added to its INPUT.
cmake_minimum_required(VERSION 3.20)
if(NOT DOXYGEN)
  message("SKIPPED: doxygen not found (apt-get install -y doxygen)")
  if("$ENV{CI}" STREQUAL "true")
    message(FATAL_ERROR "CI=true: the doxygen test must not be skipped")
  endif()
  cmake_language(EXIT 77)
endif()
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})
file(READ ${SOURCE_DIR}/Doxyfile _config)
file(WRITE ${OUT}/Doxyfile "${_config}\nOUTPUT_DIRECTORY = ${OUT}\n"
  "INPUT += ${EXTRA_INPUT}\nWARN_LOGFILE = ${OUT}/warnings.log\n")
execute_process(COMMAND ${DOXYGEN} ${OUT}/Doxyfile WORKING_DIRECTORY ${SOURCE_DIR}
  RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _err)
file(READ ${OUT}/warnings.log _warnings)
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR "doxygen failed (${_rc}):\n${_out}${_err}${_warnings}")
endif()
if(NOT _warnings STREQUAL "" OR NOT _err STREQUAL "")
  message(FATAL_ERROR "doxygen warnings:\n${_err}${_warnings}")
endif()
if(NOT EXISTS ${OUT}/html/index.html)
  message(FATAL_ERROR "doxygen wrote no ${OUT}/html/index.html")
endif()
message(STATUS "API reference: ${OUT}/html/index.html (no warnings)")
