#!/usr/bin/env bash
# Processes of one's own that misbehave, started by shoal-run --controller: one that never
# announces itself, one that answers with the wrong tick, one that crashes mid-run. shoal-run
# names each (by robot, role and command) and exits non-zero; the run's log keeps what came before.
source "$(dirname "$0")/../e2e/lib.sh"
s=$SCEN/5_1_outside_tanh.yaml
run() {  # run NAME ARGS...: shoal-run's output in $WORK/NAME.out, its exit status in $WORK/NAME.rc
  local name=$1; shift
  set +e
  "$BIN/shoal-run" --scenario $s --perception analytic --quiet --out "$WORK/$name" "$@" \
    > "$WORK/$name.out" 2>&1
  echo $? > "$WORK/$name.rc"
  set -e
  echo "--- $name: exit $(cat "$WORK/$name.rc")"; cat "$WORK/$name.out"
}
expect() {  # expect NAME TEXT: shoal-run failed and said TEXT
  [[ $(cat "$WORK/$1.rc") -ne 0 ]] || fail "$1: shoal-run exited 0"
  grep -qF -- "$2" "$WORK/$1.out" || fail "$1: shoal-run did not say: $2"
}
node="python3 test/byo/fault_node.py"

run silent --duration 20 --handshake-timeout 3 --controller 1='sleep 30'
expect silent "no announcement from controller R1 (sleep 30)"
expect silent "shoal-run: the simulator stopped:"

run wrong --duration 20 --response-timeout 1 --controller 1="$node wrong-tick"
expect wrong "shoal-run: controller R1 ($node wrong-tick) stopped answering:"
expect wrong "with a command stamped tick"
# Not taken back while the same process keeps announcing itself: one timeout, not one per tick.
[[ $(grep -c "^shoal-sim: .*stamped tick" "$WORK/wrong.out") -eq 1 ]] || fail "wrong: the same process was taken back"

run crash --duration 60 --controller 1="$node crash-at-20"
expect crash "controller R1 ($node crash-at-20) exited with status 1; stopping the run"
expect crash "crashing on purpose at cycle 20"
"$BIN/shoal-log" csv "$WORK/crash/5_1_outside_tanh-seed1.lcmlog" -o "$WORK/csv" > /dev/null 2>&1 || true
[[ $(wc -l < "$WORK/csv/truth.csv") -gt 19 ]] || fail "crash: the log lost the run before the crash"

# The same process, well behaved: exit 0, every tick answered.
run swim --duration 20 --controller 1="$node swim"
[[ $(cat "$WORK/swim.rc") -eq 0 ]] || fail "swim: shoal-run failed"
grep -q "0 late, 0 missing" "$WORK/swim.out" || fail "swim: commands were late or missing"
echo PASS
