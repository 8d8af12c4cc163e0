#!/usr/bin/env bash
# A --set reaches every process of a run: shoal-run (lockstep, separate processes) with a --set
# on the followers' controllers gives the same truth as shoal-sim in process with the same --set,
# and other truth than the run without it; the log records the override.
source "$(dirname "$0")/lib.sh"
s=$SCEN/5_1_outside_tanh.yaml
set_arg='followers.*.controller.slot.lateral_m=0.3'
common=(--scenario $s --duration 20 --perception analytic --quiet --profile default)
"$BIN/shoal-sim" "${common[@]}" --in-process --set "$set_arg" --log "$WORK/inproc.lcmlog"
"$BIN/shoal-run" "${common[@]}" --set "$set_arg" --out "$WORK" --log "$WORK/lockstep.lcmlog"
"$BIN/shoal-sim" "${common[@]}" --in-process --log "$WORK/plain.lcmlog"
"$BIN/shoal-log" compare "$WORK/inproc.lcmlog" "$WORK/lockstep.lcmlog" --channels SHOAL_TRUTH ||
  fail "in-process and lockstep truth differ with the same --set"
if "$BIN/shoal-log" compare "$WORK/inproc.lcmlog" "$WORK/plain.lcmlog" --channels SHOAL_TRUTH \
  >/dev/null; then
  fail "the --set did not change the truth"
fi
"$BIN/shoal-log" metrics "$WORK/lockstep.lcmlog" --json >"$WORK/m.json"
[ "$(json "$WORK/m.json" 'm["overrides"]')" = "['$set_arg']" ] || fail "overrides not recorded"
[ "$(json "$WORK/m.json" 'm["profile"]')" = "default" ] || fail "profile not recorded"
[ "$(json "$WORK/m.json" 'm["followers"][0]["slot_lateral_m"]')" = "0.3" ] ||
  fail "the recorded scenario does not carry the override"
# An override the controller rejects fails the run, and the error names it.
if "$BIN/shoal-run" "${common[@]}" --set 'followers.*.controller.slot.lateral_m=-1' \
  --out "$WORK" >"$WORK/bad.txt" 2>&1; then
  fail "a rejected override did not fail the run"
fi
grep -q -- "--set followers.\*.controller.slot.lateral_m=-1: " "$WORK/bad.txt" ||
  { cat "$WORK/bad.txt"; fail "the error does not name the override"; }
echo "PASS"
