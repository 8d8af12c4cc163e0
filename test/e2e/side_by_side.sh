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
# After the final tick the sim reads the bus into the log until the robots' processes have gone
# (shoal-run says so) and the bus is quiet, not for its full 0.2 s; and nothing they sent is
# missing: the follower's vision and both controllers answered every stop's inputs.
drain=$(report_drain "$WORK"/*.procs/sim.report)
echo "drain after the final tick: $drain"
python3 - "$drain" <<'PY' || fail "the drain did not end when the robots' processes had gone"
import sys
s, how = sys.argv[1].split()
sys.exit(0 if how == "robots-gone" and float(s) < 0.2 else 1)
PY
python3 test/sweep/lcm_channels.py "$WORK/run.lcmlog" > "$WORK/channels.txt"
count() { sed -n "s/^$1 //p" "$WORK/channels.txt"; }
for ch in R1_LEADER R1_BLOBS R1_FINS; do
  [ "$(count SHOAL_$ch)" = "$(count SHOAL_R1_DEPTH)" ] ||
    fail "the log has $(count SHOAL_$ch) SHOAL_$ch for $(count SHOAL_R1_DEPTH) stops of robot 1"
done
[ "$(count SHOAL_R0_FINS)" = "$(count SHOAL_R0_DEPTH)" ] || fail "the log lacks fin commands of robot 0"
echo "PASS"
