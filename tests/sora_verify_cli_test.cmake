# SPDX-License-Identifier: MIT
# End-to-end check of sora-verify's exit codes and streams (the parser itself
# is unit-tested in verify_test.cpp). Run by CTest: cmake -DTOOL=<exe> -P this.
if(NOT TOOL)
  message(FATAL_ERROR "pass -DTOOL=<path to sora-verify>")
endif()

function(expect_run expected_code expect_stderr)
  execute_process(COMMAND "${TOOL}" ${ARGN}
    RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT code STREQUAL "${expected_code}")
    message(FATAL_ERROR "sora-verify ${ARGN}: exit ${code}, expected ${expected_code}\n${err}")
  endif()
  if(expect_stderr AND NOT err MATCHES "^sora-verify: ")
    message(FATAL_ERROR "sora-verify ${ARGN}: no error message on stderr (got '${err}')")
  endif()
  if(NOT expect_stderr AND NOT err STREQUAL "")
    message(FATAL_ERROR "sora-verify ${ARGN}: unexpected stderr '${err}'")
  endif()
  if(expect_stderr AND NOT out STREQUAL "")
    message(FATAL_ERROR "sora-verify ${ARGN}: a usage error must print nothing on stdout")
  endif()
endfunction()

expect_run(0 FALSE --help)
expect_run(0 FALSE --phi 0.75,0.90,0.60 --n 100)
expect_run(2 TRUE --n 0)
expect_run(2 TRUE --n nan)
expect_run(2 TRUE --phi 1,2)
expect_run(2 TRUE --phi 1,x,3)
expect_run(2 TRUE --phi)
expect_run(2 TRUE --bogus)
