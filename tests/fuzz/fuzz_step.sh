#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# sora — one step of the fuzz checks, run by CTest (tests/fuzz/CMakeLists.txt):
#   fuzz_step.sh build       <source dir> <fuzz build dir> <generator>
#   fuzz_step.sh run         <target> <source dir> <fuzz build dir> <seconds>
#   fuzz_step.sh regressions <target> <source dir> <fuzz build dir>
# build configures tests/fuzz/project with clang (once) and builds it; run
# fuzzes <target> for a bounded time with a fixed seed from its seed corpus
# (tests/fuzz/corpus/<target>, plus, for the trace reader, the head of each
# shared trace in ../shared/traces, read where it lies); regressions runs
# <target> once on every committed input in tests/fuzz/regressions/<target>.
# Exits 77 (CTest SKIP_RETURN_CODE) when clang or its libFuzzer runtime is
# missing, saying what to install — except with CI=true, where that fails.
set -euo pipefail
step=$1

need_clang() {
  local missing=()
  command -v clang++ >/dev/null 2>&1 || missing+=(clang++)
  command -v clang >/dev/null 2>&1 || missing+=(clang)
  if ((${#missing[@]} == 0)); then
    local rt
    rt=$(clang++ -print-file-name=libclang_rt.fuzzer-x86_64.a 2>/dev/null || true)
    [[ -f "$rt" ]] || missing+=("libFuzzer runtime")
  fi
  if ((${#missing[@]})); then
    echo "SKIPPED: ${missing[*]} not found (apt-get install -y clang libclang-rt-14-dev)"
    if [[ "${CI:-}" == "true" ]]; then
      echo "CI=true: fuzz tests must not be skipped" >&2
      exit 1
    fi
    exit 77
  fi
}

case $step in
  build)
    src=$2 bin=$3 generator=${4:-}
    need_clang
    if [[ ! -f "$bin/CMakeCache.txt" ]]; then
      cmake -S "$src/tests/fuzz/project" -B "$bin" ${generator:+-G "$generator"} \
        -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo
    fi
    # One job: CTest already runs two tests at a time on a shared machine.
    cmake --build "$bin" -j1
    ;;
  run)
    target=$2 src=$3 bin=$4 seconds=$5
    need_clang
    exe="$bin/$target"
    [[ -x "$exe" ]] || { echo "fuzz: $exe was not built" >&2; exit 1; }
    # A fresh output corpus each run, so the run depends only on the seed
    # corpus, the seed and the time (the fuzzer adds what it finds here).
    work="$bin/run-$target"
    rm -rf "$work"
    mkdir -p "$work/corpus" "$work/artifacts" "$work/seeds"
    dirs=("$src/tests/fuzz/corpus/$target")
    if [[ $target == fuzz_trace_reader ]]; then
      # Seeds from the recorded traces: the header and first rows of each,
      # prefixed with the reader's mode byte (0: auto-detect).
      traces="$src/../shared/traces"
      n=0
      if [[ -d "$traces" ]]; then
        while IFS= read -r -d '' f; do
          n=$((n + 1))
          { printf '\0'; head -c 2048 "$f"; } >"$work/seeds/trace_$n"
        done < <(find "$traces" -name '*.csv' -print0 | sort -z)
      fi
      echo "fuzz: $n seed(s) from $traces"
      dirs+=("$work/seeds")
    fi
    max_len=4096
    # -timeout: one input may take at most 10 s (a hang is a failure);
    # -rss_limit_mb: a leak or runaway allocation is one too.
    out=$("$exe" "$work/corpus" "${dirs[@]}" -seed=1 -max_total_time="$seconds" \
      -max_len=$max_len -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
      -artifact_prefix="$work/artifacts/" 2>&1) && rc=0 || rc=$?
    # The fuzzer's log is long; its findings and final statistics are what matter.
    grep -v -e '^#[0-9]*.*\(NEW\|REDUCE\|pulse\)' <<<"$out" | tail -n 60
    if ((rc != 0)); then
      echo "fuzz: $target found a failing input (exit $rc), saved in $work/artifacts:" >&2
      ls -l "$work/artifacts" >&2 || true
      exit 1
    fi
    execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' <<<"$out" | grep -o '[0-9]*$' || true)
    echo "fuzz: $target: ${execs:-?} executions in ${seconds} s, no failure"
    ;;
  regressions)
    target=$2 src=$3 bin=$4
    need_clang
    exe="$bin/$target"
    [[ -x "$exe" ]] || { echo "fuzz: $exe was not built" >&2; exit 1; }
    dir="$src/tests/fuzz/regressions/$target"
    failed=0 total=0
    for f in "$dir"/*; do
      [[ -f "$f" ]] || continue
      total=$((total + 1))
      if out=$(timeout 60 "$exe" -timeout=10 -rss_limit_mb=2048 "$f" 2>&1); then
        echo "ok:     $(basename "$f")"
      else
        failed=$((failed + 1))
        echo "FAILED: $(basename "$f")"
        grep -e 'fuzz property failed' -e 'runtime error' -e 'ERROR:' -e 'timeout' <<<"$out" | head -n 5
      fi
    done
    ((total > 0)) || { echo "fuzz: no regression inputs in $dir" >&2; exit 1; }
    echo "$((total - failed)) passed, $failed failed"
    ((failed == 0))
    ;;
  *)
    echo "fuzz_step.sh: unknown step '$step'" >&2
    exit 2
    ;;
esac
