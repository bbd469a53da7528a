# SPDX-License-Identifier: MIT
# sora — CMake toolchain file for GCC arm-none-eabi (Cortex-M, bare metal).
#
#   cmake -S . -B build-m4f --toolchain toolchain/arm-none-eabi.cmake -DSORA_CPU=cortex-m4f
#
# SORA_CPU (required; no default) picks the core: cortex-m0, cortex-m0plus, cortex-m3, cortex-m4f,
# cortex-m7, cortex-m33 (or use the thin per-core files next to this one).
# Debian: apt-get install gcc-arm-none-eabi libnewlib-arm-none-eabi
#         libstdc++-arm-none-eabi-newlib
#
# Flags go through CMAKE_<LANG>_FLAGS_INIT so a user's CMAKE_CXX_FLAGS still
# adds to them. Every object gets its own section (-ffunction-sections
# -fdata-sections) so a firmware link with --gc-sections keeps only what it
# calls. The code is freestanding C++ without exceptions or RTTI, as the core
# requires.
include_guard(GLOBAL)

set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)

set(SORA_TOOLCHAIN_PREFIX "arm-none-eabi-" CACHE STRING "Prefix of the cross tools")
find_program(CMAKE_C_COMPILER ${SORA_TOOLCHAIN_PREFIX}gcc REQUIRED)
find_program(CMAKE_CXX_COMPILER ${SORA_TOOLCHAIN_PREFIX}g++ REQUIRED)
set(CMAKE_ASM_COMPILER ${CMAKE_C_COMPILER})
find_program(CMAKE_AR ${SORA_TOOLCHAIN_PREFIX}ar REQUIRED)
find_program(CMAKE_RANLIB ${SORA_TOOLCHAIN_PREFIX}ranlib REQUIRED)
find_program(CMAKE_OBJCOPY ${SORA_TOOLCHAIN_PREFIX}objcopy)
find_program(CMAKE_SIZE ${SORA_TOOLCHAIN_PREFIX}size)
find_program(CMAKE_NM ${SORA_TOOLCHAIN_PREFIX}nm)

# _sora_fail(<message>...): stop with a configure error. The toolchain file
# runs inside project()'s system detection, where CMake carries on to look
# for the build tool after an error and adds "CMAKE_MAKE_PROGRAM is not set"
# and "CMAKE_CXX_COMPILER not set" to the real message; the compilers are
# found above, and a placeholder make program silences the rest: cmake
# itself, which exists and answers the --version query the Ninja generator
# makes. A normal variable, never cached; nothing is generated after the error.
macro(_sora_fail)
  if(NOT CMAKE_MAKE_PROGRAM)
    set(CMAKE_MAKE_PROGRAM "${CMAKE_COMMAND}")
  endif()
  message(FATAL_ERROR ${ARGN})
endmacro()

set(_sora_cpus cortex-m0 cortex-m0plus cortex-m3 cortex-m4f cortex-m7 cortex-m33)
list(JOIN _sora_cpus ", " _sora_cpu_list)
# No default core: building for the wrong one links but then faults on the
# board (or, worse, runs with the wrong float ABI), so the user must say.
if(NOT DEFINED SORA_CPU OR SORA_CPU STREQUAL "")
  _sora_fail("sora: set the target core with -DSORA_CPU=<core>, one of: "
             "${_sora_cpu_list} (or use toolchain/<core>.cmake)")
endif()
if(NOT SORA_CPU IN_LIST _sora_cpus)
  _sora_fail("sora: SORA_CPU='${SORA_CPU}' is not one of ${_sora_cpu_list}")
endif()
set(SORA_CPU "${SORA_CPU}" CACHE STRING "Target core: ${_sora_cpu_list}")
set_property(CACHE SORA_CPU PROPERTY STRINGS ${_sora_cpus})
# The -mcpu flags below reach the cache (CMAKE_<LANG>_FLAGS) on the first
# configure only, so a build directory stays with the core it was made for:
# a changed SORA_CPU would silently keep the old flags. try_compile projects
# get SORA_CPU passed in and have no cache entry of their own.
if(DEFINED CACHE{SORA_CPU_CONFIGURED} AND NOT SORA_CPU STREQUAL SORA_CPU_CONFIGURED)
  _sora_fail("sora: this build directory was configured for SORA_CPU=${SORA_CPU_CONFIGURED}, "
             "not ${SORA_CPU}: use a fresh build directory for another core "
             "(or delete its CMakeCache.txt and CMakeFiles/)")
endif()
set(SORA_CPU_CONFIGURED "${SORA_CPU}" CACHE INTERNAL "SORA_CPU this build directory's flags are for")
# try_compile projects see the same core.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES SORA_CPU SORA_TOOLCHAIN_PREFIX)

if(SORA_CPU STREQUAL "cortex-m0")
  set(_sora_arch "-mcpu=cortex-m0 -mthumb -mfloat-abi=soft")
elseif(SORA_CPU STREQUAL "cortex-m0plus")
  set(_sora_arch "-mcpu=cortex-m0plus -mthumb -mfloat-abi=soft")
elseif(SORA_CPU STREQUAL "cortex-m3")
  set(_sora_arch "-mcpu=cortex-m3 -mthumb -mfloat-abi=soft")
elseif(SORA_CPU STREQUAL "cortex-m4f")
  set(_sora_arch "-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16")
elseif(SORA_CPU STREQUAL "cortex-m7")
  # Double-precision FPv5, as on the MPS2 AN500 and most M7 parts.
  set(_sora_arch "-mcpu=cortex-m7 -mthumb -mfloat-abi=hard -mfpu=fpv5-d16")
else()  # cortex-m33
  set(_sora_arch "-mcpu=cortex-m33 -mthumb -mfloat-abi=hard -mfpu=fpv5-sp-d16")
endif()

# No OS to run a test executable on: compiler checks build a static library.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(_sora_common "${_sora_arch} -ffunction-sections -fdata-sections")
set(CMAKE_C_FLAGS_INIT "${_sora_common} -ffreestanding")
set(CMAKE_CXX_FLAGS_INIT "${_sora_common} -ffreestanding -fno-exceptions -fno-rtti")
set(CMAKE_ASM_FLAGS_INIT "${_sora_arch}")
set(CMAKE_EXE_LINKER_FLAGS_INIT "-Wl,--gc-sections")
# Firmware convention (and what docs/benchmark.md is measured with): -O2, not
# CMake's host default -O3, which grows code for little gain on these cores.
# (CMake appends its own -O3 to a *_RELEASE_INIT, so this is a cache default;
# -DCMAKE_CXX_FLAGS_RELEASE=... still overrides it.)
set(CMAKE_C_FLAGS_RELEASE "-O2 -DNDEBUG" CACHE STRING "Flags for Release builds")
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG" CACHE STRING "Flags for Release builds")

# Libraries and headers come from the cross sysroot only; programs from the host.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
