# SPDX-License-Identifier: MIT
# sora-accuracy: prints the accuracy table of every integrator against the
# double reference (the harness itself lives in sora::host_sim, tested in
# tests/accuracy_test.cpp; this is only the printing main).
add_executable(sora-accuracy main.cpp)
target_link_libraries(sora-accuracy PRIVATE sora::host_sim sora_warnings)
