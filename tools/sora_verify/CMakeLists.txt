# SPDX-License-Identifier: MIT
# sora-verify: the SORA paper's numerical check of R_SORA (eq. (19)-(24)).
# sora_verify_lib holds the computations, argument parsing and formatting
# (tested in tests/verify_test.cpp); main.cpp only wires them to argv/stdout.
add_library(sora_verify_lib STATIC
  src/sequences.cpp
  src/options.cpp
  src/report.cpp
)
target_include_directories(sora_verify_lib PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sora_verify_lib PUBLIC sora::core PRIVATE sora_warnings)

add_executable(sora_verify main.cpp)
target_link_libraries(sora_verify PRIVATE sora_verify_lib sora_warnings)
set_target_properties(sora_verify PROPERTIES
  OUTPUT_NAME sora-verify
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tools)
