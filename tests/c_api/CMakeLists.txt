# SPDX-License-Identifier: MIT
# The C API (sora/sora.h, sora/port/sora_pipeline.h) tested from a C99
# file, against closed-form references; the chip behind the pipeline is the
# simulator's register-file model (examples/common/sim_gyro.*, the same
# simulated board the examples run on). Plain and under ASan+UBSan.
set(_sim_gyro ${PROJECT_SOURCE_DIR}/examples/common/sim_gyro.cpp)

function(sora_c_api_test name)
  cmake_parse_arguments(ARG "" "" "LIBS;OPTIONS" ${ARGN})
  add_executable(${name} c_api_test.c ${_sim_gyro})
  set_target_properties(${name} PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/examples/common)
  target_compile_options(${name} PRIVATE ${ARG_OPTIONS})
  target_link_options(${name} PRIVATE ${ARG_OPTIONS})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} sora_warnings m)
  add_test(NAME ${name} COMMAND ${name})
endfunction()

sora_c_api_test(c_api.tests LIBS sora::port sora::host_sim sora::core)
if(SORA_SANITIZER_TESTS)
  # -fno-sanitize=vptr: sora::port is built without RTTI (see ../CMakeLists.txt).
  sora_c_api_test(c_api.tests.sanitized
    LIBS ${_port_sanitized_lib} ${_sim_sanitized_lib} ${_core_sanitized_lib}
    OPTIONS ${SORA_SANITIZE_FLAGS} -fno-sanitize=vptr)
endif()
