# SPDX-License-Identifier: MIT
# sora-trig-error: reproduces the sin/cos error figures quoted in
# sora/fixed/trig.hpp. The measurement itself is header-only
# (trig_error.hpp) and shared with tests/fixed_trig_test.cpp.
add_executable(sora-trig-error main.cpp)
target_link_libraries(sora-trig-error PRIVATE sora::core sora_warnings)
