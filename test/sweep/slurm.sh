#!/usr/bin/env bash
# Under test/sweep/slurm_cluster.sh (a real single-node Slurm): a 40-run study (2 scenarios x 4
# lateral distances x 5 seeds) through `--backend slurm` gives 40 metrics files and a table whose
# rows are the manifest's; the same study with `--backend local`, Slurm's commands off PATH,
# gives the same metrics run by run (all but the wall-clock fields).
source "$(dirname "$0")/lib.sh"
command -v sbatch >/dev/null || fail "no sbatch: run me under test/sweep/slurm_cluster.sh"
cat >"$WORK/s40.yaml" <<YAML
name: s40
scenarios: [$SRC/config/scenarios/5_1_inside_tanh.yaml, $SRC/config/scenarios/5_1_outside_tanh.yaml]
seeds: {count: 5, first: 0}
set:
  followers.*.controller.slot.lateral_m: [0.15, 0.20, 0.25, 0.30]
duration_s: 30
perception: analytic
log: truth
metrics_from_s: 10
YAML
"$SWEEP" run "$WORK/s40.yaml" --out "$WORK/slurm" --backend slurm -j 2 --time-limit 60 ||
  fail "slurm study"
[[ $(py "len(glob.glob(sys.argv[1] + '/runs/*/metrics.json'))" "$WORK/slurm") == 40 ]] ||
  fail "not 40 metrics files"
py "[r['run_id'] for r in map(json.loads, open(sys.argv[1] + '/manifest.jsonl'))] == [r['run_id'] for r in csv.DictReader(open(sys.argv[1] + '/results.csv'))] and len(json.load(open(sys.argv[1] + '/results.json'))) == 40" "$WORK/slurm" |
  grep -qx True || fail "results rows do not match the manifest"
py "all(json.load(open(f)).get('slurm_job') for f in glob.glob(sys.argv[1] + '/runs/*/status.json'))" "$WORK/slurm" |
  grep -qx True || fail "runs not run by Slurm tasks"
[[ -f $WORK/slurm/slurm/attempt-1/job_id && ! -e $WORK/slurm/slurm/attempt-2 ]] || fail "attempts"
grep -q 'nothing of this study in the queue' <<<"$("$SWEEP" status "$WORK/slurm")" || fail "status"
# A finished study submits nothing.
"$SWEEP" run "$WORK/s40.yaml" --out "$WORK/slurm" --backend slurm 2>"$WORK/again.err" || fail rerun
[[ ! -e $WORK/slurm/slurm/attempt-2 ]] || fail "a finished study submitted a job: $(cat "$WORK/again.err")"

# The same study on the local backend with no Slurm on PATH.
mkdir "$WORK/path"
for t in sh dirname readlink; do ln -s "$(command -v $t)" "$WORK/path/$t"; done
PATH=$WORK/path "$WORK/path/sh" -c 'command -v sbatch squeue' && fail "Slurm still on PATH"
PATH=$WORK/path "$SWEEP" run "$WORK/s40.yaml" --out "$WORK/local" --backend local --quiet ||
  fail "local study"
"$PY" - "$WORK/slurm" "$WORK/local" <<'PY' || fail "metrics differ between Slurm and local"
import glob, json, os, sys
a, b = sys.argv[1:]
WALL = {'wall_time_s', 'real_time_factor', 'version'}
def strip(m):
    return {k: v for k, v in m.items() if k not in WALL}
ids = [json.loads(l)['run_id'] for l in open(a + '/manifest.jsonl')]
assert ids == [json.loads(l)['run_id'] for l in open(b + '/manifest.jsonl')]
bad = [i for i in ids if strip(json.load(open('%s/runs/%s/metrics.json' % (a, i)))) !=
       strip(json.load(open('%s/runs/%s/metrics.json' % (b, i))))]
assert not bad, bad
print('40 runs, identical metrics')
PY
echo PASS
