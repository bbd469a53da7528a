# SPDX-License-Identifier: MIT
# End-to-end check of sora-sim's exit codes, messages and outputs (the
# library behind it is unit-tested in tests/*_test.cpp). Run by CTest:
#   cmake -DTOOL=<sora-sim> -DWORK_DIR=<scratch dir> -P this
# Exit codes: 0 ok, 1 output not written, 2 bad usage, 3 bad input data,
# 4 accuracy check failed.
if(NOT TOOL OR NOT WORK_DIR)
  message(FATAL_ERROR "pass -DTOOL=<path to sora-sim> -DWORK_DIR=<dir>")
endif()
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")

# expect_run(<code> <stderr regex or ""> args...): runs the tool, checks the
# exit code; a non-empty regex must match stderr, an empty one means stderr
# must be empty. Usage errors (2) must print nothing on stdout.
function(expect_run expected_code stderr_regex)
  execute_process(COMMAND "${TOOL}" ${ARGN}
    RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
  set(last_out "${out}" PARENT_SCOPE)
  if(NOT code STREQUAL "${expected_code}")
    message(FATAL_ERROR "sora-sim ${ARGN}: exit ${code}, expected ${expected_code}\n${out}\n${err}")
  endif()
  if(stderr_regex STREQUAL "")
    if(NOT err STREQUAL "")
      message(FATAL_ERROR "sora-sim ${ARGN}: unexpected stderr '${err}'")
    endif()
  elseif(NOT err MATCHES "${stderr_regex}")
    message(FATAL_ERROR "sora-sim ${ARGN}: stderr '${err}' does not match '${stderr_regex}'")
  endif()
  if(expected_code STREQUAL "2" AND NOT out STREQUAL "")
    message(FATAL_ERROR "sora-sim ${ARGN}: a usage error must print nothing on stdout")
  endif()
endfunction()

# --help everywhere.
expect_run(0 "" --help)
expect_run(0 "" run --help)
expect_run(0 "" gen --help)

# Bad usage: 2.
expect_run(2 "^sora-sim: unknown command" bogus)
expect_run(2 "^sora-sim: run needs --trace" run)
expect_run(2 "^sora-sim: unknown option" run --trace x.csv --bogus)
expect_run(2 "^sora-sim: unknown integrator" run --trace x.csv --integrator quad)
expect_run(2 "^sora-sim: unknown format" run --trace x.csv --format tum)
expect_run(2 "^sora-sim: --odr needs" run --trace x.csv --odr -5)
expect_run(2 "^sora-sim: --rest-bias needs" run --trace x.csv --rest-bias abc)
expect_run(2 "^sora-sim: --trace needs" run --trace)
expect_run(2 "^sora-sim: --full-scale-dps" run --trace x.csv --full-scale-dps 3000)
expect_run(2 "^sora-sim: --bias and --rest-bias" run --trace x.csv --bias 0,0,0 --rest-bias 1)
expect_run(2 "^sora-sim: gen needs --motion" gen --out x.csv)
expect_run(2 "^sora-sim: gen needs --out" gen --motion constant)
expect_run(2 "^sora-sim: unknown motion" gen --motion wobble --out x.csv)
expect_run(2 "^sora-sim: --rate-dps needs" gen --motion constant --rate-dps 1,2 --out x.csv)

# Bad input data: 3, with file:line:column.
expect_run(3 "cannot open" run --trace "${WORK_DIR}/missing.csv")
file(WRITE "${WORK_DIR}/bad.csv" "t_s,gx,gy,gz\n0,0,0,0\n0.001,x,0,0\n")
expect_run(3 "^sora-sim: .*bad.csv:3:2: not a number: 'x'" run --trace "${WORK_DIR}/bad.csv")
file(WRITE "${WORK_DIR}/unit.csv" "t,gx,gy,gz\n0,0,0,0\n")
expect_run(3 "unit.csv:1:1: time column 't' has no unit" run --trace "${WORK_DIR}/unit.csv")
file(WRITE "${WORK_DIR}/header_only.csv" "t_s,gx,gy,gz\n")
expect_run(3 "header_only.csv:2: no data" run --trace "${WORK_DIR}/header_only.csv")
file(WRITE "${WORK_DIR}/no_truth.csv" "t_s,gx,gy,gz\n0,0,0,0\n0.001,0,0,0\n")
expect_run(3 "no sample with truth" run --trace "${WORK_DIR}/no_truth.csv" --start-from-truth)
expect_run(3 "no truth to check against" run --trace "${WORK_DIR}/no_truth.csv" --max-error-deg 1)

# gen, then run on what it wrote, with every output.
expect_run(0 "" gen --motion coning --duration 2 --rate-hz 500 --out "${WORK_DIR}/cone.csv")
expect_run(0 "" gen --motion constant --duration 1 --out "${WORK_DIR}/spin.csv")
expect_run(0 "" gen --motion random --duration 1 --seed 7 --out "${WORK_DIR}/random.csv")
expect_run(0 "" gen --motion varied --duration 3 --out "${WORK_DIR}/varied.csv")
expect_run(0 "" run --trace "${WORK_DIR}/cone.csv" --start-from-truth --integrator all --odr 500
  --csv "${WORK_DIR}/cone_q.csv" --tum "${WORK_DIR}/cone.tum" --svg "${WORK_DIR}/cone.svg"
  --every 0.5 --max-error-deg 0.5 --max-numerical-rad 1e-4)
if(NOT last_out MATCHES "fixed" OR NOT last_out MATCHES "exact")
  message(FATAL_ERROR "run printed no summary:\n${last_out}")
endif()
foreach(f cone_q.csv cone.tum cone.svg)
  if(NOT EXISTS "${WORK_DIR}/${f}")
    message(FATAL_ERROR "run did not write ${f}")
  endif()
endforeach()
file(STRINGS "${WORK_DIR}/cone_q.csv" csv_lines)
list(LENGTH csv_lines n)
if(NOT n EQUAL 1002)  # header + start + 1000 steps
  message(FATAL_ERROR "cone_q.csv has ${n} lines, expected 1002")
endif()
find_program(XMLLINT xmllint)
if(XMLLINT)
  execute_process(COMMAND "${XMLLINT}" --noout "${WORK_DIR}/cone.svg" RESULT_VARIABLE xml_code
    ERROR_VARIABLE xml_err)
  if(NOT xml_code EQUAL 0)
    message(FATAL_ERROR "cone.svg is not well-formed XML:\n${xml_err}")
  endif()
elseif("$ENV{CI}" STREQUAL "true")
  message(FATAL_ERROR "xmllint (Debian libxml2-utils) is missing: the SVG check cannot run under CI")
else()
  message(STATUS "SKIPPED: SVG well-formedness check (install libxml2-utils for xmllint)")
endif()
expect_run(0 "" run --trace "${WORK_DIR}/random.csv" --chip none --odr 400 --integrator fixed
  --start-from-truth)
# Mocked chips: each by name, and what a chip cannot do is a usage error.
foreach(chip lsm6dso bmi088 mpu6500 l3gd20h)
  expect_run(0 "" run --trace "${WORK_DIR}/spin.csv" --chip ${chip} --start-from-truth)
  if(NOT last_out MATCHES "mocked ${chip} over SPI")
    message(FATAL_ERROR "--chip ${chip}: the summary does not name the chip:\n${last_out}")
  endif()
endforeach()
expect_run(0 "" run --trace "${WORK_DIR}/spin.csv" --chip mpu6050)
if(NOT last_out MATCHES "mocked mpu6050 over I2C")
  message(FATAL_ERROR "--chip mpu6050 must default to I2C:\n${last_out}")
endif()
expect_run(0 "" run --trace "${WORK_DIR}/spin.csv" --chip icm42688 --bus i2c --no-fifo)
if(NOT last_out MATCHES "over I2C" OR last_out MATCHES "FIFO")
  message(FATAL_ERROR "--bus i2c --no-fifo not honoured:\n${last_out}")
endif()
expect_run(2 "unknown chip 'bmi270'" run --trace "${WORK_DIR}/spin.csv" --chip bmi270)
expect_run(2 "not one the chip has" run --trace "${WORK_DIR}/spin.csv" --chip l3gd20h --full-scale-dps 1000)
expect_run(2 "ODR 400 Hz is not one the chip has" run --trace "${WORK_DIR}/spin.csv" --odr 400)
expect_run(2 "no SPI" run --trace "${WORK_DIR}/spin.csv" --chip mpu6050 --bus spi)
expect_run(2 "--sensitivity needs --chip none" run --trace "${WORK_DIR}/spin.csv" --sensitivity 100)
expect_run(2 "need a chip" run --trace "${WORK_DIR}/spin.csv" --chip none --bus i2c)
expect_run(0 "" run --trace "${WORK_DIR}/spin.csv" --chip-noise-dps 0.1 --chip-bias-dps 0.5,0,0
  --chip-scale-error 0.001,0,0 --chip-lag 2 --seed 9)
# The varied scenario does not start at rest: the estimate is made, and a warning says so.
expect_run(0 "warning: --rest-bias 0.5: the window is not at rest: rms rate [0-9.e+-]+ rad/s" run
  --trace "${WORK_DIR}/varied.csv" --format csv --rest-bias 0.5)

# An output that cannot be written: 1.
expect_run(1 "cannot create" run --trace "${WORK_DIR}/spin.csv" --csv "${WORK_DIR}/no/such/dir.csv")

# A failed accuracy check: 4 (the summary is still printed).
expect_run(4 "accuracy check failed: fixed: numerical error" run --trace "${WORK_DIR}/spin.csv"
  --start-from-truth --max-numerical-rad 0)
expect_run(4 "accuracy check failed: float: error vs truth" run --trace "${WORK_DIR}/spin.csv"
  --start-from-truth --integrator float --max-error-deg 0)

# The default scenario prints its summary, and its exit code is its verdict.
execute_process(COMMAND "${TOOL}" RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(out MATCHES "all targets met\n$")
  set(expected 0)
elseif(out MATCHES "TARGET MISSED\n$")
  set(expected 4)
else()
  message(FATAL_ERROR "sora-sim (default) printed no verdict:\n${out}\n${err}")
endif()
if(NOT code STREQUAL "${expected}" OR NOT out MATCHES "default scenario")
  message(FATAL_ERROR "sora-sim (default): exit ${code} for its verdict (expected ${expected})\n${out}")
endif()

# --progress: a progress line on stderr even when it is not a terminal
# (every 65536 samples, so the trace needs more than that).
expect_run(0 "" gen --motion constant --duration 70 --out "${WORK_DIR}/long.csv")
expect_run(0 "sora-sim: +[0-9.]+% +65536 samples" run --trace "${WORK_DIR}/long.csv" --progress)
