#!/usr/bin/env bash
# A controller killed mid-run: the sim names it, turns its fins off, keeps going to the end, and
# takes it back when it is started again. Nothing recorded before is lost.
source "$(dirname "$0")/lib.sh"
s=$SCEN/4_3_two_followers.yaml
url='udpm://239.255.76.67:7668?ttl=0&recv_buf_size=8388608'
for id in 1 2; do "$BIN/shoal-vision" --robot $id --config $s --lcm-url "$url" > "$WORK/v$id.out" 2>&1 & done
for id in 0 1 2; do "$BIN/shoal-controller" --robot $id --scenario $s --lcm-url "$url" > "$WORK/c$id.out" 2>&1 & pids[$id]=$!; done
duration=400
"$BIN/shoal-sim" --scenario $s --lockstep --duration $duration --lcm-url "$url" \
  --response-timeout 1 --log "$WORK/run.lcmlog" > "$WORK/sim.out" 2> "$WORK/sim.err" &
sim=$!
# Wait until the run is under way (truth recorded), then kill the right follower's controller.
for _ in $(seq 100); do [[ -s "$WORK/run.lcmlog" ]] && break; sleep 0.1; done
sleep 0.5
kill -0 ${pids[1]} 2>/dev/null || fail "the run ended before the controller could be killed"
kill -9 ${pids[1]}
sleep 2
"$BIN/shoal-controller" --robot 1 --scenario $s --lcm-url "$url" > "$WORK/c1b.out" 2>&1 &
wait $sim || fail "shoal-sim exited with $? after losing a controller"
cat "$WORK/sim.out"
grep -q 'shoal-controller --robot 1 did not answer' "$WORK/sim.out" || fail "the lost controller was not named"
grep -q 'controller R1 rejoined' "$WORK/sim.out" || fail "the restarted controller did not rejoin"
"$BIN/shoal-log" csv "$WORK/run.lcmlog" -o "$WORK/csv" > /dev/null
last=$(tail -n 1 "$WORK/csv/truth.csv" | cut -d, -f1)
[[ $last -ge $((duration * 1000000 - 1000000)) ]] || fail "the truth stops at $last us, before the end of the run"
echo "PASS"
