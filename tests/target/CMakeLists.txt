# SPDX-License-Identifier: MIT
# sora — on-target checks, registered from the host build.
#
# For each core a CTest fixture cross-builds target/ (toolchain/arm-none-eabi.cmake,
# build dir <build>/target-<core>) at test time, then runs the target test
# image in QEMU, the freestanding link check and the benchmark image. Without
# the cross tools or QEMU every one of these tests reports SKIPPED (CTest
# SKIP_RETURN_CODE 77) and says what to install; with CI=true it fails instead.
# target.benchmark_budget compares the benchmark with docs/benchmark.md.

# The committed reference values must be what the generator prints now.
add_executable(sora_gen_target_reference ${PROJECT_SOURCE_DIR}/target/tests/gen_reference.cpp)
target_include_directories(sora_gen_target_reference PRIVATE ${PROJECT_SOURCE_DIR}/target/tests)
target_link_libraries(sora_gen_target_reference PRIVATE sora::core sora_warnings)
add_test(NAME target.reference_data_up_to_date
  COMMAND sora_gen_target_reference --check ${PROJECT_SOURCE_DIR}/target/tests/reference_data.hpp)

# The firmware-path image's expected bits: the host's run of the same cases.
add_executable(sora_gen_firmware_reference ${PROJECT_SOURCE_DIR}/target/tests/gen_firmware_reference.cpp)
target_include_directories(sora_gen_firmware_reference PRIVATE ${PROJECT_SOURCE_DIR}/target/tests)
target_link_libraries(sora_gen_firmware_reference PRIVATE sora::host_sim sora::port sora::core
  sora_warnings)
add_test(NAME target.firmware_reference_up_to_date
  COMMAND sora_gen_firmware_reference --check
          ${PROJECT_SOURCE_DIR}/target/tests/firmware_reference.hpp)

set(SORA_TARGET_CORES cortex-m0 cortex-m3 cortex-m4f cortex-m7 CACHE STRING
  "Cores whose target tests run in QEMU from CTest")
set(_step ${CMAKE_CURRENT_SOURCE_DIR}/target_step.sh)
foreach(core IN LISTS SORA_TARGET_CORES)
  set(_bin ${CMAKE_BINARY_DIR}/target-${core})
  add_test(NAME target.${core}.build
    COMMAND bash ${_step} build ${core} ${PROJECT_SOURCE_DIR} ${_bin} ${CMAKE_GENERATOR})
  set_tests_properties(target.${core}.build PROPERTIES
    FIXTURES_SETUP target_${core} SKIP_RETURN_CODE 77 TIMEOUT 1200 LABELS target)
  foreach(step IN ITEMS test linkcheck bench)
    add_test(NAME target.${core}.${step}
      COMMAND bash ${_step} ${step} ${core} ${PROJECT_SOURCE_DIR} ${_bin})
    set_tests_properties(target.${core}.${step} PROPERTIES
      FIXTURES_REQUIRED target_${core} SKIP_RETURN_CODE 77 TIMEOUT 600 LABELS target)
  endforeach()
  set_tests_properties(target.${core}.bench PROPERTIES FIXTURES_SETUP target_bench)
endforeach()

# The whole firmware path (chip model -> bus -> driver -> pipeline -> fixed
# integrator) inside the emulated core, against the host's bits: the
# Cortex-M4F the issue asks for, and the other mps2 cores as well (well
# under a second each). The microbit's 16 KiB of RAM cannot hold it.
foreach(core IN ITEMS cortex-m3 cortex-m4f cortex-m7)
  if(core IN_LIST SORA_TARGET_CORES)
    add_test(NAME target.${core}.firmware
      COMMAND bash ${_step} firmware ${core} ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/target-${core})
    set_tests_properties(target.${core}.firmware PROPERTIES
      FIXTURES_REQUIRED target_${core} SKIP_RETURN_CODE 77 TIMEOUT 600 LABELS target)
  endif()
endforeach()

# The remaining listed cores: the cross build alone (sora::core, and the
# images where QEMU has a board for the core), to prove they compile.
set(SORA_TARGET_BUILD_ONLY_CORES cortex-m0plus cortex-m33 CACHE STRING
  "Cores that CTest only cross-builds")
foreach(core IN LISTS SORA_TARGET_BUILD_ONLY_CORES)
  add_test(NAME target.${core}.build
    COMMAND bash ${_step} build ${core} ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/target-${core}
            ${CMAKE_GENERATOR})
  set_tests_properties(target.${core}.build PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 1200 LABELS target)
endforeach()

# Fails when an update costs > 10% more instructions than docs/benchmark.md says.
list(JOIN SORA_TARGET_CORES " " _cores)
add_test(NAME target.benchmark_budget
  COMMAND bash ${_step} budget "${_cores}" ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(target.benchmark_budget PROPERTIES
  FIXTURES_REQUIRED target_bench SKIP_RETURN_CODE 77 TIMEOUT 60 LABELS target)
