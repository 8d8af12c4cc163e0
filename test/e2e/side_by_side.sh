#!/usr/bin/env bash
# Scenario 4.1 end to end (shoal-run: sim, vision, controllers as separate processes, lockstep,
# rendered cameras): the follower ends beside the leader, judged from SHOAL_TRUTH.
source "$(dirname "$0")/lib.sh"
"$BIN/shoal-run" --scenario $SCEN/4_1_side_by_side.yaml --out "$WORK" --quiet --log "$WORK/run.lcmlog"
"$BIN/shoal-log" metrics "$WORK/run.lcmlog" --from 40 --json > "$WORK/m.json"
"$BIN/shoal-log" metrics "$WORK/run.lcmlog" --from 40
final=$(json "$WORK/m.json" "m['followers'][0]['final_dist_slot_m']")
mean=$(json "$WORK/m.json" "m['followers'][0]['dist_slot_mean_m']")
depth=$(json "$WORK/m.json" "m['followers'][0]['depth_offset_mean_m']")
collisions=$(json "$WORK/m.json" "m['followers'][0]['collisions']")
echo "final distance to the slot $final m, mean over the steady window $mean m, depth offset $depth m"
# Beside the leader at the end: within 1 BL (0.13 m) of the slot 200 mm to its right, and in
# its plane (depth within 0.1 m).
python3 -c "import sys; sys.exit(0 if $final < 0.13 and abs($depth) < 0.1 else 1)" ||
  fail "the follower did not end beside the leader"
echo "PASS"
