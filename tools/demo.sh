#!/usr/bin/env bash
# The main job, end to end on what exists so far: builds fieldtrack and solves the shipped
# calibration problems offline (the interfaces.md example and a six-mark runway survey).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bash "$root/tools/setup.sh" "$root/build" >/dev/null
for problem in two_points six_points; do
  echo "== fieldtrack solve docs/examples/$problem.json"
  "$root/build/bin/fieldtrack" solve "$root/docs/examples/$problem.json"
done
