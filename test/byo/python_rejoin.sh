#!/usr/bin/env bash
# A Python controller (shoal.node) killed mid-run and started again by hand, as one does on a
# robot: the sim names it, runs on without it, and takes it back when it announces itself, as
# for shoal-controller (test/e2e/kill_controller.sh). Started by hand from the SHOAL_* variables.
source "$(dirname "$0")/../e2e/lib.sh"
s=$SCEN/5_1_outside_tanh.yaml
url='udpm://239.255.76.67:7668?ttl=0&recv_buf_size=8388608'
py=${SHOAL_VENV_PYTHON:-$BIN/../venv/bin/python3}
"$BIN/shoal-vision" --robot 1 --config $s --lcm-url "$url" > "$WORK/v1.out" 2>&1 &
"$BIN/shoal-controller" --robot 0 --scenario $s --lcm-url "$url" > "$WORK/c0.out" 2>&1 &
start_follower() {
  SHOAL_ROBOT_ID=1 SHOAL_LCM_URL=$url SHOAL_SCENARIO=$s "$py" examples/python/follower.py \
    > "$WORK/c1.$1.out" 2>&1 &
  follower=$!
}
start_follower a
"$BIN/shoal-sim" --scenario $s --lockstep --duration 500 --perception rendered --lcm-url "$url" \
  --response-timeout 1 --log "$WORK/run.lcmlog" > "$WORK/sim.out" 2> "$WORK/sim.err" &
sim=$!
# Under way: past the handshake, images recorded.
for _ in $(seq 200); do [[ $(stat -c %s "$WORK/run.lcmlog" 2>/dev/null || echo 0) -gt 500000 ]] && break; sleep 0.05; done
kill -0 $follower 2>/dev/null || fail "the run ended before the follower could be killed"
kill -9 $follower
# Started again at once: Python's start-up overlaps the sim's --response-timeout wait, and the new
# process is taken back at its first announcement after the sim has named the old one.
start_follower b
wait $sim || fail "shoal-sim exited with $? after losing the Python controller"
cat "$WORK/sim.out" "$WORK/c1.b.out"
grep -q 'shoal-controller --robot 1 did not answer' "$WORK/sim.out" || fail "the killed controller was not named"
grep -q 'controller R1 rejoined' "$WORK/sim.out" || fail "the restarted controller did not rejoin"
"$BIN/shoal-log" metrics "$WORK/run.lcmlog" --json > "$WORK/m.json"
[[ $(json "$WORK/m.json" "m['followers'][0]['converged']") == True ]] || fail "the follower did not converge after rejoining"
echo PASS
