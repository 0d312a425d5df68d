#!/usr/bin/env bash
# The main job, end to end: builds fieldtrack, then runs fieldtrack-demo — the real fieldtrackd
# against a simulated turntable (pty) and a simulated vision system (UDP): guided calibration over
# the control socket, an approach tracked with the turntable following the aircraft, and a summary
# of the daemon's output against the simulator's truth. Arguments go to fieldtrack-demo (--help).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bash "$root/tools/setup.sh" "$root/build" >/dev/null
exec "$root/build/bin/fieldtrack-demo" "$@"
