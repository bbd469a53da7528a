# SPDX-License-Identifier: MIT
# sora-linux-gyro's argument handling, without hardware: --help, and every
# bad argument refused with exit 2 before any device is opened (a device
# path that does not exist would otherwise say "cannot open", exit 1).
# Run by CTest: cmake -DTOOL=<sora-linux-gyro> -P this
if(NOT TOOL)
  message(FATAL_ERROR "pass -DTOOL=<path to sora-linux-gyro>")
endif()
set(missing /nonexistent/sora-test-device)

# expect_run(<code> <stdout regex or ""> <stderr regex or ""> args...)
function(expect_run expected_code out_regex err_regex)
  execute_process(COMMAND "${TOOL}" ${ARGN}
    RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT code STREQUAL "${expected_code}")
    message(FATAL_ERROR "sora-linux-gyro ${ARGN}: exit ${code}, expected ${expected_code}\n${out}\n${err}")
  endif()
  if(NOT out_regex STREQUAL "" AND NOT out MATCHES "${out_regex}")
    message(FATAL_ERROR "sora-linux-gyro ${ARGN}: stdout '${out}' does not match '${out_regex}'")
  endif()
  if(NOT err_regex STREQUAL "" AND NOT err MATCHES "${err_regex}")
    message(FATAL_ERROR "sora-linux-gyro ${ARGN}: stderr '${err}' does not match '${err_regex}'")
  endif()
  if(expected_code STREQUAL "2" AND NOT out STREQUAL "")
    message(FATAL_ERROR "sora-linux-gyro ${ARGN}: a usage error must print nothing on stdout")
  endif()
endfunction()

# --help: exit 0, every chip with its datasheet default I2C address.
expect_run(0 "usage: sora-linux-gyro" "" --help)
expect_run(0 "usage: sora-linux-gyro" "" lsm6dso i2c ${missing} -h)
foreach(row IN ITEMS "icm42688 +0x68" "lsm6dso +0x6A" "bmi088 +0x68" "mpu6050 +0x68" "mpu6500 +0x68"
                     "l3gd20h +0x6A")
  expect_run(0 "${row}" "" --help)
endforeach()

# Bad usage: exit 2, said on stderr, nothing opened (the device is missing,
# so reaching the open would give exit 1 and "cannot open").
expect_run(2 "" "expected CHIP BUS DEVICE")
expect_run(2 "" "expected CHIP BUS DEVICE" icm42688 spi)
expect_run(2 "" "unknown chip 'icm20948'" icm20948 spi ${missing})
expect_run(2 "" "bus must be spi or i2c, not 'uart'" icm42688 uart ${missing})
expect_run(2 "" "bus must be spi or i2c, not 'SPI'" icm42688 SPI ${missing})
expect_run(2 "" "no SPI interface" mpu6050 spi ${missing})
expect_run(2 "" "I2C address '0x80' is not 0x08..0x77" lsm6dso i2c ${missing} 0x80)
expect_run(2 "" "I2C address '0x03' is not" lsm6dso i2c ${missing} 0x03)
expect_run(2 "" "I2C address '6a' is not" lsm6dso i2c ${missing} 6a)
expect_run(2 "" "I2C address '0x' is not" lsm6dso i2c ${missing} 0x)
expect_run(2 "" "SECONDS '0' is not 1..86400" lsm6dso i2c ${missing} 0x6b 0)
expect_run(2 "" "SECONDS 'ten' is not" icm42688 spi ${missing} ten)
expect_run(2 "" "unexpected argument 'extra'" icm42688 spi ${missing} 5 extra)
expect_run(2 "" "unexpected argument '7'" lsm6dso i2c ${missing} 0x6a 5 7)

# Valid arguments reach the device: a missing one is reported with errno.
expect_run(1 "" "${missing}: cannot open: No such file or directory" lsm6dso i2c ${missing})
expect_run(1 "" "cannot open: No such file or directory" icm42688 spi ${missing} 3)
expect_run(1 "" "cannot open" l3gd20h i2c ${missing} 0x6b 2)
