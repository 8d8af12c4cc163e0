#!/usr/bin/env bash
# The paper's follower in Python (examples/python/follower.py) in robot 1's place, in lockstep:
# the whole 500 s of 5.1 outside tanh, rendered (seed 0) and analytic (seed 1). Its commands equal
# shoal-controller's, so the trajectories equal the in-process run's bit for bit, and it converges.
source "$(dirname "$0")/../e2e/lib.sh"
s=$SCEN/5_1_outside_tanh.yaml
for cfg in "rendered 0" "analytic 1"; do
  read -r p seed <<< "$cfg"
  "$BIN/shoal-run" --scenario $s --perception $p --seed $seed --quiet --out "$WORK/$p" \
    --controller 1='python3 examples/python/follower.py' > "$WORK/$p.out" 2>&1 \
    || { cat "$WORK/$p.out"; fail "$p: shoal-run failed"; }
  cat "$WORK/$p.out"
  log=$WORK/$p/5_1_outside_tanh-seed$seed.lcmlog
  "$BIN/shoal-sim" --scenario $s --perception $p --seed $seed --in-process --quiet \
    --log "$WORK/$p-inproc.lcmlog" > /dev/null
  "$BIN/shoal-log" compare "$WORK/$p-inproc.lcmlog" "$log" --channels 'SHOAL_TRUTH|SHOAL_R1_FINS' \
    || fail "$p: the run with the Python follower differs from the in-process run"
  "$BIN/shoal-log" metrics "$log" --json > "$WORK/$p.json"
  conv=$(json "$WORK/$p.json" "m['followers'][0]['converged']")
  sd=$(json "$WORK/$p.json" "round(1000 * m['followers'][0]['dist_leader_std_m'], 1)")
  echo "$p seed $seed: converged $conv, distance sd $sd mm"
  [[ $conv == True ]] || fail "$p: the Python follower did not converge"
  python3 -c "import sys; sys.exit(0 if $sd <= 15 else 1)" || fail "$p: sd $sd mm > 15 mm"
done
# Every robot in Python (--controller '*'=...), leaders too, under a profile: the process reads
# SHOAL_SCENARIO, the scenario with --profile applied, and the run equals the in-process one.
s=$SCEN/5_2_two_leaders.yaml
"$BIN/shoal-run" --scenario $s --perception analytic --seed 2 --duration 100 --quiet \
  --profile reference --out "$WORK/all" --controller '*=python3 examples/python/follower.py' \
  > "$WORK/all.out" 2>&1 || { cat "$WORK/all.out"; fail "every robot in Python: shoal-run failed"; }
cat "$WORK/all.out"
[[ $(ls "$WORK"/all/*.procs/controller_R*.log | wc -l) -eq 8 ]] || fail "not every robot ran follower.py"
"$BIN/shoal-sim" --scenario $s --perception analytic --seed 2 --duration 100 --in-process --quiet \
  --profile reference --log "$WORK/all-inproc.lcmlog" > /dev/null
"$BIN/shoal-log" compare "$WORK/all-inproc.lcmlog" "$WORK"/all/*.lcmlog --channels 'SHOAL_TRUTH|SHOAL_R[0-9]+_FINS' \
  || fail "every robot in Python: the run differs from the in-process run"
echo PASS
