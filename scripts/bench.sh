#!/usr/bin/env bash
# `make bench`: the Google Benchmark suites (repetitions, aggregates only, JSON into
# bench-results/), shoal-sweep's studies (scripts/bench_sweep.py), the robot side's costs
# (scripts/bench_robot.py), the Gymnasium environments (scripts/bench_gym.py), shoal-fit's time
# (scripts/bench_fit.py), then the end-to-end runs (scripts/bench_e2e.py), which regenerate
# docs/BENCHMARKS.md. Builds nothing: `make bench` has built BUILD already.
# Usage: scripts/bench.sh [BUILD] [--quick] [more bench_e2e.py flags]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-build}
shift || true
[[ $build = /* ]] || build=$root/$build
quick=0
sweep_reps=3
prev=
for a in "$@"; do
  [[ $a == --quick ]] && quick=1
  [[ $prev == --reps ]] && sweep_reps=$a
  [[ $a == --reps=* ]] && sweep_reps=${a#--reps=}
  prev=$a
done
reps=${BENCH_REPETITIONS:-$([[ $quick == 1 ]] && echo 3 || echo 5)}
out=$root/bench-results
mkdir -p "$out"

echo "bench: $(uptime)"
shopt -s nullglob
benches=("$build"/bin/bench_*)
if [[ ${#benches[@]} -eq 0 ]]; then
  echo "bench: no $build/bin/bench_* (configure with -DSHOAL_BUILD_BENCHMARKS=ON)" >&2
  exit 1
fi
for b in "${benches[@]}"; do
  name=$(basename "$b")
  echo "bench: $name --benchmark_repetitions=$reps"
  # In a private network namespace: bench_bus opens udpm buses (multicast stays on loopback).
  "$build/bin/shoal-netns" "$b" --benchmark_repetitions="$reps" \
    --benchmark_report_aggregates_only=true \
    --benchmark_out="$out/gbench_$name.json" --benchmark_out_format=json
done

# shoal-sweep's figures (bench-results/sweep.json), which bench_e2e.py puts in the document.
/usr/bin/python3 "$root/scripts/bench_sweep.py" --build "$build" --reps "$sweep_reps" \
  --out "$out/sweep.json"

# What the robot side costs on a robot (bench-results/robot.json, which bench_e2e.py renders):
# instructions per cycle under callgrind and qemu, peak memory, sizes, the installed size on
# Debian 12 arm64 (apt: network), the Pi Zero estimate. A failure leaves the section saying
# "not measured" rather than stopping the benchmarks (nor an older robot.json standing).
rm -f "$out/robot.json"
robot_args=()
[[ $quick == 1 ]] && robot_args=(--quick)
/usr/bin/python3 "$root/scripts/bench_robot.py" --build "$build" --out "$out/robot.json" \
  "${robot_args[@]}" || echo "bench: scripts/bench_robot.py failed; its section says not measured" >&2

# The Gymnasium environments' steps per second on one core (bench-results/gym.json, which
# bench_e2e.py renders with its two goals): one environment and vectors of them, the same loop in
# C++, the authors' simulator's cost per step. A failure leaves what it did not measure saying
# "not measured".
rm -f "$out/gym.json"
gym_args=()
[[ $quick == 1 ]] && gym_args=(--quick)
/usr/bin/python3 "$root/scripts/bench_gym.py" --build "$build" --out "$out/gym.json" \
  "${gym_args[@]}" || echo "bench: scripts/bench_gym.py failed; what it did not measure says not measured" >&2

# shoal-fit's time for about 10 minutes of tracks (bench-results/fit.json: a section and a goal).
rm -f "$out/fit.json"
fit_args=()
[[ $quick == 1 ]] && fit_args=(--quick)
/usr/bin/python3 "$root/scripts/bench_fit.py" --build "$build" --out "$out/fit.json" \
  "${fit_args[@]}" || echo "bench: scripts/bench_fit.py failed; its section says not measured" >&2

cmd="scripts/bench.sh${*:+ $*} (Google Benchmark: --benchmark_repetitions=$reps)"
exec python3 "$root/scripts/bench_e2e.py" --build "$build" --gbench "$out" --command "$cmd" "$@"
