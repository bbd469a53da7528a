// SPDX-License-Identifier: MIT
// sora — stops a build below C++17 with one clear message.
//
// Every public sora header includes this first, so a translation unit
// compiled as C++14 or older reports "sora needs C++17" before any error the
// C++17 code itself would cause (inline variables, if constexpr, _v traits).
// MSVC keeps __cplusplus at 199711L unless /Zc:__cplusplus is given; its
// _MSVC_LANG holds the language level chosen with /std.
#pragma once

#if defined(_MSVC_LANG)
#if _MSVC_LANG < 201703L
#error "sora needs C++17"
#endif
#elif __cplusplus < 201703L
#error "sora needs C++17"
#endif
