# SPDX-License-Identifier: MIT
# sora — the examples/ as a user builds them (CTest label `consumer`).
#
# examples/c on this host: built here against this build's libraries and
# run (virtual time, simulated ICM-42688-P); it checks its own attitude.
# The bare-metal examples and examples/c for a Cortex-M0: each a CMake
# project of its own over the sora tree, cross-configured and built at test
# time (build dirs <build>/examples/<name>), then run in QEMU, where each
# image checks its attitude and exits non-zero on a mismatch. Without the
# cross tools or QEMU these report SKIPPED (exit 77); with CI=true they fail.
set(_examples ${PROJECT_SOURCE_DIR}/examples)
set(_common ${_examples}/common)

add_executable(sora_c_example_host ${_examples}/c/main.c ${_common}/board_host_sim.c
  ${_common}/sim_gyro.cpp ${_common}/console.c)
set_target_properties(sora_c_example_host PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
  C_EXTENSIONS OFF)
target_include_directories(sora_c_example_host PRIVATE ${_common})
target_compile_definitions(sora_c_example_host PRIVATE EXAMPLE_SIMULATED_GYRO=1)
target_link_libraries(sora_c_example_host PRIVATE sora::port sora::host_sim sora::core sora_warnings)
add_test(NAME consumer.c.host COMMAND sora_c_example_host)
set_tests_properties(consumer.c.host PROPERTIES LABELS consumer PASS_REGULAR_EXPRESSION "PASS: ")

set(_step ${CMAKE_CURRENT_SOURCE_DIR}/example_step.sh)
# <example dir> <core> <QEMU machine> <images...>
set(_cross_examples
  "bare-metal-m0|cortex-m0|microbit|bare_metal_m0,bare_metal_m0_isr"
  "bare-metal-m4f|cortex-m4f|mps2-an386|bare_metal_m4f,bare_metal_m4f_isr"
  "c|cortex-m0|microbit|sora_c_example")
foreach(_entry IN LISTS _cross_examples)
  string(REPLACE "|" ";" _fields "${_entry}")
  list(GET _fields 0 _dir)
  list(GET _fields 1 _core)
  list(GET _fields 2 _machine)
  list(GET _fields 3 _images)
  string(REPLACE "," ";" _images "${_images}")
  set(_name ${_dir}-${_core})
  set(_bin ${CMAKE_BINARY_DIR}/examples/${_name})
  add_test(NAME consumer.${_name}.build
    COMMAND bash ${_step} build ${_examples}/${_dir} ${_core} ${_bin} ${CMAKE_GENERATOR})
  set_tests_properties(consumer.${_name}.build PROPERTIES
    FIXTURES_SETUP example_${_name} SKIP_RETURN_CODE 77 TIMEOUT 1200 LABELS consumer)
  foreach(_image IN LISTS _images)
    add_test(NAME consumer.${_name}.${_image}
      COMMAND bash ${_step} run ${_bin}/${_image}.elf ${_machine})
    set_tests_properties(consumer.${_name}.${_image} PROPERTIES
      FIXTURES_REQUIRED example_${_name} SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS consumer)
  endforeach()
endforeach()

# examples/linux: its own project over the sora tree, built for this host
# (sora-linux-gyro; nothing here opens a real /dev/spidev).
if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
  add_test(NAME consumer.linux.build
    COMMAND bash ${_step} host-build ${_examples}/linux ${CMAKE_BINARY_DIR}/examples/linux-host
            ${CMAKE_GENERATOR} sora_linux_gyro)
  set_tests_properties(consumer.linux.build PROPERTIES TIMEOUT 1200 LABELS consumer)
endif()
