# SPDX-License-Identifier: MIT
# sora-coning: prints (or writes, --write) the coning drift table of
# docs/coning_table.md. The measurement itself is sora/sim/coning_drift.hpp,
# tested in tests/coning_test.cpp.
add_executable(sora-coning main.cpp)
target_link_libraries(sora-coning PRIVATE sora::host_sim sora_warnings)
