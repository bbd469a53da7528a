# SPDX-License-Identifier: MIT
# sora-sim: replay gyro traces (or generated motion) through the integrators
# and measure them. The work is in sora::sim_io (tested in tests/); this is
# the command line around it. Exit codes: see main.cpp.
add_executable(sora_sim main.cpp)
target_link_libraries(sora_sim PRIVATE sora::sim_io sora_warnings)
set_target_properties(sora_sim PROPERTIES
  OUTPUT_NAME sora-sim
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tools)

# Throughput of reader + integrators + metrics (samples per second). A
# benchmark to run by hand, not a test: timings on a shared machine are noise.
add_executable(sora_sim_bench bench.cpp)
target_link_libraries(sora_sim_bench PRIVATE sora::sim_io sora_warnings)
set_target_properties(sora_sim_bench PROPERTIES
  OUTPUT_NAME sora-sim-bench
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tools)
