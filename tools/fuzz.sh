#!/usr/bin/env bash
# The libFuzzer targets of tests/fuzz/ (docs/testing.md), built with clang-14 under ASan and UBSan in
# build-fuzz/ (tools/setup.sh installs clang-14, libclang-rt-14-dev and libfuzzer-14-dev if missing).
#   tools/fuzz.sh --smoke          every target for a fixed number of runs from its seeds and regressions,
#                                  the same inputs on any machine; fails on the first finding
#   tools/fuzz.sh TARGET SECONDS   one target for that long; its corpus grows in build-fuzz/corpus/TARGET
# A finding leaves its input (crash-*, leak-*, timeout-*, oom-*) in a findings directory, printed;
# once fixed, it belongs in tests/fuzz/regressions/TARGET/, which every ctest run replays.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build="$root/build-fuzz"
# Runs per target in the smoke: chosen so that the whole smoke, a cold build included, stays within
# five minutes on a 2-core machine (docs/testing.md has the measurement).
smoke_runs=${FIELDTRACK_FUZZ_SMOKE_RUNS:-10000}

usage() {
  echo "usage: tools/fuzz.sh --smoke | tools/fuzz.sh TARGET SECONDS" >&2
  exit 2
}
[ $# -ge 1 ] || usage
if [ "$1" != "--smoke" ]; then
  [ $# -eq 2 ] && [[ "$2" =~ ^[0-9]+$ ]] || usage
fi

bash "$root/tools/setup.sh" "$build" -DFIELDTRACK_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++-14
targets=$(cd "$root/tests/fuzz" && ls fuzz_*.cpp | sed 's/^fuzz_//; s/\.cpp$//')
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1

# fuzz TARGET CORPUS FINDINGS ARGS...: the target over its seeds and regressions; new inputs go to
# CORPUS, the input of a finding to FINDINGS.
fuzz() {
  local target=$1 corpus=$2 findings=$3
  shift 3
  local inputs=("$root/tests/fuzz/corpus/$target")
  [ -d "$root/tests/fuzz/regressions/$target" ] && inputs+=("$root/tests/fuzz/regressions/$target")
  mkdir -p "$corpus" "$findings"
  "$build/fuzz/fuzz_$target" -max_len=4096 -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$findings/" "$@" "$corpus" "${inputs[@]}"
}

if [ "$1" = "--smoke" ]; then
  work=$(mktemp -d "${TMPDIR:-/tmp}/fieldtrack-fuzz.XXXXXX")
  for target in $targets; do
    log="$work/$target.log"
    if ! fuzz "$target" "$work/$target" "$work/findings/$target" -runs="$smoke_runs" -seed=1 >"$log" 2>&1; then
      tail -40 "$log" >&2
      echo "fuzz smoke: $target found something; its input is in $work/findings/$target/" >&2
      exit 1
    fi
    echo "fuzz smoke: $target: $(grep -E '^#[0-9]+[[:space:]]+DONE' "$log" | tail -1)"
  done
  rm -rf "$work"
  echo "fuzz smoke: $(echo "$targets" | wc -w) targets, $smoke_runs runs each, no finding"
  exit 0
fi

target=$1
[ -x "$build/fuzz/fuzz_$target" ] || { echo "tools/fuzz.sh: no target '$target' (have: $(echo $targets))" >&2; exit 2; }
status=0
fuzz "$target" "$build/corpus/$target" "$build/findings/$target" -max_total_time="$2" || status=$?
if [ "$status" -ne 0 ]; then
  echo "tools/fuzz.sh: $target found something; its input is in $build/findings/$target/" >&2
fi
exit "$status"
