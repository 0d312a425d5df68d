#!/usr/bin/env bash
# Format and static checks of project code: clang-format (.clang-format) and clang-tidy
# (.clang-tidy) over the sources in BUILD_DIR/compile_commands.json. Any finding fails. clang-tidy
# skips the units it found clean before with the same input (tools/tidy_cached.py).
#   tools/lint.sh BUILD_DIR
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:?usage: tools/lint.sh BUILD_DIR}
cd "$root"

mapfile -t sources < <(git ls-files -- '*.cpp' '*.hpp' 2>/dev/null || find calib transforms drivers daemon tools tests bench -name '*.[ch]pp')
clang-format --dry-run --Werror "${sources[@]}"

mapfile -t units < <(printf '%s\n' "${sources[@]}" | grep -E '^(calib|transforms|drivers|daemon|tools)/.*\.cpp$')
log="$build/clang-tidy.log"
status=0
# Units whose preprocessed input, flags, checks and tool are unchanged since they were found clean
# are not checked again (tools/tidy_cached.py says how the key is made).
python3 "$root/tools/tidy_cached.py" "$build" "${units[@]}" -j 2 >"$log" 2>&1 || status=$?
grep -v -E '^[0-9]+ warnings? (and [0-9]+ errors? )?generated\.$|^Suppressed [0-9]+ warnings|^Use -header-filter' "$log" || true
if [ "$status" -ne 0 ]; then
  echo "lint: clang-tidy found problems (full log: $log)" >&2
  exit 1
fi
echo "lint: ${#sources[@]} files formatted, ${#units[@]} translation units clean"
