#!/usr/bin/env bash
# A malformed sweep file gets a named error, FILE:LINE: KEY: problem, like a malformed
# scenario: exit status 2, no traceback, nothing run.
source "$(dirname "$0")/lib.sh"
S=$SRC/config/scenarios/5_1_inside_tanh.yaml
check() {  # check NAME EXPECTED_MESSAGE <<< sweep text
  cat >"$WORK/$1.yaml"
  rc=0
  "$SWEEP" run "$WORK/$1.yaml" --out "$WORK/out-$1" 2>"$WORK/$1.err" || rc=$?
  [[ $rc == 2 ]] || fail "$1: exit $rc, want 2: $(cat "$WORK/$1.err")"
  grep -qF "shoal-sweep: $WORK/$1.yaml:$2" "$WORK/$1.err" ||
    fail "$1: got '$(cat "$WORK/$1.err")', want '$WORK/$1.yaml:$2'"
  ! grep -q Traceback "$WORK/$1.err" || fail "$1: a traceback"
  [[ ! -e $WORK/out-$1/manifest.jsonl ]] || fail "$1: a manifest was written"
}
check unknown_key "4: seed: unknown key" <<YAML
name: bad
scenarios: [$S]
seeds: {count: 2}
seed: 3
YAML
check bad_count "3: seeds.count: expected an integer, got 'two'" <<YAML
name: bad
scenarios: [$S]
seeds: {count: two}
YAML
check bad_mode "4: mode: expected one of in-process, lockstep, got 'lock-step'" <<YAML
name: bad
scenarios: [$S]
seeds: [0, 1]
mode: lock-step
YAML
check bad_log "4: log: expected one of none, truth, all, got 'images'" <<YAML
name: bad
scenarios: [$S]
seeds: [0]
log: images
YAML
check missing_scenario "4: scenarios[1]: no such scenario file" <<YAML
name: bad
scenarios:
  - $S
  - nosuch.yaml
seeds: [0]
YAML
check missing_key "1: scenarios: missing required key 'scenarios'" <<YAML
name: bad
seeds: [0]
YAML
check syntax "3: YAML syntax error" <<YAML
name: bad
scenarios: [$S
seeds: [0]
YAML
check bad_set_key "5: set.followers.*.controller.slot.lateral[0]: --set followers.*.controller.slot.lateral=0.2: followers.*.controller.slot.lateral: unknown key" <<YAML
name: bad
scenarios: [$S]
seeds: [0]
set:
  followers.*.controller.slot.lateral: [0.2]
YAML
check bad_set_value "7: set.followers.*.controller.slot.lateral_m[1]:" <<YAML
name: bad
scenarios: [$S]
seeds: [0]
set:
  followers.*.controller.slot.lateral_m:
    - 0.2
    - wide
YAML
check bad_profile "4: profiles[0]: unknown profile 'fast'" <<YAML
name: bad
scenarios: [$S]
seeds: [0]
profiles: [fast]
YAML
check bad_duration "4: duration_s: -5 must be > 0" <<YAML
name: bad
scenarios: [$S]
seeds: [0]
duration_s: -5
YAML
check not_a_map "1: the file must be a YAML mapping" <<YAML
- just
- a list
YAML
rc=0
"$SWEEP" run "$WORK/nosuch.yaml" --out "$WORK/o" 2>"$WORK/e" || rc=$?
[[ $rc == 2 ]] && grep -q "nosuch.yaml: cannot open file" "$WORK/e" || fail "missing file: $(cat "$WORK/e")"
rc=0
"$SWEEP" status "$WORK/nowhere" 2>"$WORK/e" || rc=$?
[[ $rc == 2 ]] && grep -q "no study here" "$WORK/e" || fail "status of no study: $(cat "$WORK/e")"
# --backend slurm where Slurm's commands are not: named, no traceback.
mkdir "$WORK/path"
for t in sh dirname readlink; do ln -s "$(command -v $t)" "$WORK/path/$t"; done
printf 'name: ok\nscenarios: [%s]\nseeds: [0]\nduration_s: 2\n' "$S" > "$WORK/ok.yaml"
rc=0
PATH=$WORK/path "$SWEEP" run "$WORK/ok.yaml" --out "$WORK/o2" --backend slurm 2>"$WORK/e" || rc=$?
[[ $rc == 2 ]] && grep -q "sbatch not found on PATH" "$WORK/e" || fail "no sbatch: $(cat "$WORK/e")"
echo PASS
