#!/usr/bin/env bash
# Scenario 4.1 end to end (shoal-run: sim, vision, controllers as separate processes, lockstep,
# rendered cameras): the follower ends beside the leader, judged from SHOAL_TRUTH.
source "$(dirname "$0")/lib.sh"
"$BIN/shoal-run" --scenario $SCEN/4_1_side_by_side.yaml --out "$WORK" --quiet --log "$WORK/run.lcmlog"
"$BIN/shoal-log" metrics "$WORK/run.lcmlog" --from 40 --json > "$WORK/m.json"
"$BIN/shoal-log" metrics "$WORK/run.lcmlog" --from 40
ahead=$(json "$WORK/m.json" "m['followers'][0]['final_ahead_m']")
right=$(json "$WORK/m.json" "m['followers'][0]['final_right_m']")
below=$(json "$WORK/m.json" "m['followers'][0]['final_below_m']")
echo "the follower ends $ahead m ahead of the leader, $right m to its right, $below m below it"
# Beside the leader: on its right (the slot is 200 mm at +90 degrees) between 0.1 and 0.35 m,
# within 1.5 BL (0.2 m) fore and aft, and in its plane (within 0.1 m).
python3 -c "import sys; sys.exit(0 if 0.1 < $right < 0.35 and abs($ahead) < 0.2 and abs($below) < 0.1 else 1)" ||
  fail "the follower did not end beside the leader"
echo "PASS"
