#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# sora — one step of the example checks, run by CTest (tests/examples/CMakeLists.txt):
#   example_step.sh build <example dir> <core> <build dir> <generator>
#       configures (once) and builds examples/<example> as a user would: its
#       own CMake project over the sora tree, cross-compiled for <core>;
#       prints each image's flash/RAM use
#   example_step.sh host-build <example dir> <build dir> <generator> <target>
#       configures (once) and builds one target of examples/<example> for
#       this host, as its README says
#   example_step.sh run <elf> <qemu machine>
#       runs an image in QEMU; passes when it exits 0 and printed PASS
# Exits 77 (CTest SKIP_RETURN_CODE) when the cross tools or QEMU are
# missing, saying which — except with CI=true, where that is a failure
# (as tests/target/target_step.sh).
set -euo pipefail
step=$1

need() {
  local missing=()
  for tool in "$@"; do command -v "$tool" >/dev/null 2>&1 || missing+=("$tool"); done
  if ((${#missing[@]})); then
    echo "SKIPPED: ${missing[*]} not found (apt-get install -y gcc-arm-none-eabi" \
         "libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib qemu-system-arm)"
    if [[ "${CI:-}" == "true" ]]; then
      echo "CI=true: example tests must not be skipped" >&2
      exit 1
    fi
    exit 77
  fi
}

case $step in
  build)
    example=$2 core=$3 bin=$4 generator=${5:-}
    need arm-none-eabi-g++ arm-none-eabi-size cmake
    src=$(cd "$example/../.." && pwd)
    if [[ ! -f "$bin/CMakeCache.txt" ]]; then
      cmake -S "$example" -B "$bin" ${generator:+-G "$generator"} \
        --toolchain "$src/toolchain/$core.cmake" -DCMAKE_BUILD_TYPE=Release
    fi
    # One job: CTest already runs two tests at a time on a shared machine.
    cmake --build "$bin" -j1
    for elf in "$bin"/*.elf; do
      # Berkeley format: text (flash, with .data's initial values) and
      # data + bss (RAM, including the reserved .stack section).
      arm-none-eabi-size -B "$elf" | awk -v f="$(basename "$elf")" 'NR == 2 {
        printf "%s: flash %d bytes, RAM %d bytes (data %d + bss/stack %d)\n",
               f, $1 + $2, $2 + $3, $2, $3 }'
    done
    ;;
  host-build)
    example=$2 bin=$3 generator=${4:-} target=$5
    if [[ ! -f "$bin/CMakeCache.txt" ]]; then
      cmake -S "$example" -B "$bin" ${generator:+-G "$generator"} -DCMAKE_BUILD_TYPE=Release
    fi
    cmake --build "$bin" -j1 --target "$target"
    ;;
  run)
    elf=$2 machine=$3
    need qemu-system-arm
    out=$(timeout 300 qemu-system-arm -M "$machine" -nographic -monitor none -serial none \
      -semihosting-config enable=on,target=native -kernel "$elf" 2>&1) && rc=0 || rc=$?
    echo "$out"
    [[ $rc -eq 0 ]] || { echo "$(basename "$elf"): QEMU exit status $rc" >&2; exit 1; }
    grep -q '^PASS: ' <<<"$out" || { echo "$(basename "$elf"): no PASS line" >&2; exit 1; }
    ;;
  *)
    echo "example_step.sh: unknown step '$step'" >&2
    exit 2
    ;;
esac
