#!/usr/bin/env bash
# The paper's section 5 figures: for each 5.1 scenario (inside / outside, zones / tanh) SEEDS
# trials with the random initial conditions of trial i = seed i, and the two 5.2 scenarios; each
# run in process and recorded, then drawn by `shoal-log plot`. Analytic perception by default,
# as the authors' simulator did (PERCEPTION=rendered for the cameras).
# Usage: scripts/figures.sh [BUILD] [OUT]     (env: SEEDS=5 PERCEPTION=analytic DURATION=)
set -euo pipefail
build=${1:-build}
out=${2:-out/figures}
seeds=${SEEDS:-5}
perception=${PERCEPTION:-analytic}
mkdir -p "$out/logs"
dur=()
if [[ -n "${DURATION:-}" ]]; then dur=(--duration "$DURATION"); fi
for s in 5_1_inside_zones 5_1_outside_zones 5_1_inside_tanh 5_1_outside_tanh; do
  logs=()
  for seed in $(seq 1 "$seeds"); do
    log="$out/logs/$s-seed$seed.lcmlog"
    "$build/bin/shoal-sim" --scenario "config/scenarios/$s.yaml" --in-process --seed "$seed" \
      --perception "$perception" --quiet --log "$log" "${dur[@]}" > /dev/null
    logs+=("$log")
  done
  "$build/bin/shoal-log" plot "${logs[@]}" -o "$out/$s.png"
  for log in "${logs[@]}"; do "$build/bin/shoal-log" metrics "$log" --json > "${log%.lcmlog}.json"; done
done
for s in 5_2_hexagon 5_2_two_leaders; do
  log="$out/logs/$s-seed1.lcmlog"
  "$build/bin/shoal-sim" --scenario "config/scenarios/$s.yaml" --in-process --seed 1 \
    --perception "$perception" --quiet --log "$log" "${dur[@]}" > /dev/null
  "$build/bin/shoal-log" plot "$log" -o "$out/$s.png"
  "$build/bin/shoal-log" metrics "$log"
done
python3 - "$out" <<'PY'
import glob, json, os, statistics, sys
out = sys.argv[1]
print("section 5.1, from SHOAL_TRUTH, steady window = second half of each 500 s trial:")
for s in ["5_1_inside_zones", "5_1_outside_zones", "5_1_inside_tanh", "5_1_outside_tanh"]:
    ms = [json.load(open(f)) for f in sorted(glob.glob(os.path.join(out, "logs", s + "-seed*.json")))]
    fs = [m["followers"][0] for m in ms]
    print("  %-18s %d trials: distance to slot median %.3f m (trial means %s), to leader %.3f m, converged %d/%d"
          % (s, len(fs), statistics.median(f["dist_slot_mean_m"] for f in fs),
             " ".join("%.2f" % f["dist_slot_mean_m"] for f in fs),
             statistics.median(f["dist_leader_mean_m"] for f in fs),
             sum(f["converged"] for f in fs), len(fs)))
PY
echo "figures: $out/*.png"
