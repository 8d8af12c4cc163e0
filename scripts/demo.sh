#!/usr/bin/env bash
# The main job: a paper scenario end to end, as separate processes (shoal-sim, shoal-vision per
# follower, shoal-controller per robot) in lockstep over LCM, then the formation figures from the
# recorded ground truth.
set -euo pipefail
build=${1:-build}
scenario=${2:-config/scenarios/4_1_side_by_side.yaml}
shift 2 || true
echo "demo: running $scenario end to end (shoal-run: sim + vision + controllers, lockstep, rendered cameras)"
exec "$build/bin/shoal-run" --scenario "$scenario" --metrics "$@"
