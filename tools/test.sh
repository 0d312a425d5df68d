#!/usr/bin/env bash
# Builds fieldtrack and runs every test. With --sanitize: the same tests built with AddressSanitizer
# and UndefinedBehaviorSanitizer, in their own build folder, any finding fatal.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)

SECONDS=0
if [ "${1:-}" = "--sanitize" ]; then
  build="$root/build-asan"
  bash "$root/tools/setup.sh" "$build" -DFIELDTRACK_SANITIZE=ON -DFIELDTRACK_BUILD_BENCH=OFF
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1
  export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
else
  build="$root/build"
  bash "$root/tools/setup.sh" "$build"
fi
echo "test: setup and build took $SECONDS s"
stage() {  # stage NAME COMMAND...: runs it and says how long it took, for CI's budget
  local start=$SECONDS
  "${@:2}"
  echo "test: $1 took $((SECONDS - start)) s (load $(cut -d' ' -f1-3 /proc/loadavg))"
}
stage ctest ctest --test-dir "$build" --output-on-failure -j2 --timeout 600
if [ "${1:-}" = "--sanitize" ]; then
  stage fuzz-smoke bash "$root/tools/fuzz.sh" --smoke   # every fuzz target for a fixed number of runs (docs/testing.md)
fi
if [ "${1:-}" != "--sanitize" ]; then
  stage lint bash "$root/tools/lint.sh" "$build"
  stage package bash "$root/tools/check-package.sh" "$build"   # the unit, the .deb installed and removed, the daemon it starts
fi
