// SPDX-License-Identifier: MIT
// sora link check — shared bits of the minimal -nostdlib images. Inputs come
// from volatile objects so nothing is constant-folded away; every checked
// entry point is a noinline extern "C" function (lc_*), a root for the
// stack analysis (linkcheck.py reads GCC's -fcallgraph-info output).
#pragma once

#include <cstdint>

#define SORA_LC_ROOT extern "C" __attribute__((noinline, used))

namespace sora_lc {
inline volatile std::int32_t g_in[8];
inline volatile std::int32_t g_out;
}  // namespace sora_lc
