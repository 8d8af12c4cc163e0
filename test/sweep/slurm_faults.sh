#!/usr/bin/env bash
# Under test/sweep/slurm_cluster.sh: faults in a Slurm study, one array task per run. Run s1's
# task is killed (scancel --signal=KILL), run s2 hangs past its time limit, run s3 fails once,
# and run s4's task process dies at once (kill -9: a node lost), leaving its status 'running'.
# Each is detected from the run files and squeue (no sacct here: no accounting storage), only
# those four are resubmitted (attempt 2's array), the study completes, and their status files
# say attempt 2; s1's own process (the pid its status names, checked in /proc) dies with its
# task. With --retries 0 the command exits non-zero naming the failed run.
source "$(dirname "$0")/lib.sh"
source "$(dirname "$0")/child.sh"
hang='sleep 100000'  # the command line of a run hanging by SHOAL_SWEEP_TEST_FAULTS
command -v sbatch >/dev/null || fail "no sbatch: run me under test/sweep/slurm_cluster.sh"
! command -v sacct >/dev/null || ! sacct -n >/dev/null 2>&1 || fail "sacct works here; the test means to do without"
f=$(sweep_file faults none in-process analytic 6 10)
export SHOAL_SWEEP_TEST_FAULTS='*-s1-*:hang-once,*-s2-*:hang-once,*-s3-*:fail-once,*-s4-*:hang-once'
D=$WORK/faults
"$SWEEP" run "$f" --out "$D" --backend slurm --chunk 1 --time-limit 6 2>"$WORK/run.err" &
sp=$!
bg_pids+=($sp)
# Wait for s1 to be running in its task, then kill that task.
for _ in $(seq 300); do
  [[ $(status_of "$D" '*-s1-*' state 2>/dev/null) == running ]] && break
  sleep 0.1
done
[[ $(status_of "$D" '*-s1-*' state) == running ]] || fail "s1 never ran: $(cat "$WORK/run.err")"
job=$(cat "$D/slurm/attempt-1/job_id")
task=$(status_of "$D" '*-s1-*' slurm_job)
child=$(run_child "$D" '*-s1-*' "$hang")
# status while it runs: the run in its Slurm task, and the job in the queue.
st=$("$SWEEP" status "$D")
grep -q "running: $(basename "$D"/runs/*-s1-*) (Slurm task $task, attempt 1)" <<<"$st" &&
  grep -q "slurm: job $job: .*running" <<<"$st" || fail "status during the study: $st"
scancel --signal=KILL "$task" || fail "scancel $task"
# s4: its task's process (shoal-sweep task) killed outright; nothing of it writes a word.
for _ in $(seq 300); do
  [[ $(status_of "$D" '*-s4-*' state 2>/dev/null) == running ]] && break
  sleep 0.1
done
[[ $(status_of "$D" '*-s4-*' state) == running ]] || fail "s4 never ran"
task_pid=$(status_of "$D" '*-s4-*' pid)
[[ $task_pid =~ ^[0-9]+$ ]] || fail "s4's status names no task process (pid $task_pid)"
kill -KILL "$task_pid"
wait $sp || fail "study did not complete: $(cat "$WORK/run.err")"
gone_within "$child" "$hang" "s1's task killed"
for s in 1 2 3 4; do
  [[ $(status_of "$D" "*-s$s-*" attempt) == 2 && $(status_of "$D" "*-s$s-*" state) == done ]] ||
    fail "s$s: not done at attempt 2"
done
for s in 0 5; do
  [[ $(status_of "$D" "*-s$s-*" attempt) == 1 ]] || fail "s$s was rerun"
done
first() { py "json.load(open(glob.glob(sys.argv[1] + '/runs/' + sys.argv[2] + '/status.attempt1.json')[0])).get('state')" "$D" "$1"; }
[[ $(first '*-s1-*') == killed ]] || fail "s1's first attempt: $(first '*-s1-*'), want killed"
[[ $(first '*-s2-*') == timeout ]] || fail "s2's first attempt: $(first '*-s2-*'), want timeout"
[[ $(first '*-s3-*') == failed ]] || fail "s3's first attempt: $(first '*-s3-*'), want failed"
[[ $(first '*-s4-*') == killed ]] || fail "s4's first attempt: $(first '*-s4-*'), want killed"
grep -q 'left the queue while the run was running' "$D"/runs/*-s4-*/status.attempt1.json ||
  fail "s4 not found by its task leaving the queue: $(cat "$D"/runs/*-s4-*/status.attempt1.json)"
# Attempt 2's array held those four runs and no other.
py "sorted(sum(json.load(open(sys.argv[1] + '/slurm/attempt-2/tasks.json'))['chunks'], [])) == sorted(os.path.basename(glob.glob(sys.argv[1] + '/runs/*-s%d-*' % s)[0]) for s in (1, 2, 3, 4))" "$D" |
  grep -qx True || fail "attempt 2 resubmitted other runs: $(cat "$D/slurm/attempt-2/tasks.json")"
[[ ! -e $D/slurm/attempt-3 ]] || fail "a third attempt"
grep -q '4 runs at attempt 2' <<<"$("$SWEEP" status "$D")" || fail "status: $("$SWEEP" status "$D")"

# A run left 'running' by a task that vanished without a word is marked killed by the driver.
"$PY" - "$D" <<'PY' || fail "a vanished task's run was not marked killed"
import json, os, sys, time
sys.path.insert(0, os.environ['SHOAL_BIN'] + '/../python')
from shoal.sweep import layout, slurm
d = sys.argv[1]
run = {'run_id': 'vanished'}
os.makedirs(layout.run_dir(d, 'vanished'))
layout.write_status(d, 'vanished', state=layout.State.RUNNING, attempt=1, slurm_job='999_0',
                    started_unix=time.time())
slurm.reconcile(d, [run], '999', 60)
assert layout.read_status(d, 'vanished')['state'] == 'killed'
PY

# --sbatch-arg goes to sbatch as it is: a partition that does not exist is sbatch's error.
rc=0
"$SWEEP" run "$f" --out "$WORK/nopart" --backend slurm --sbatch-arg=--partition=nosuch \
  --quiet 2>"$WORK/nopart.err" || rc=$?
[[ $rc == 2 ]] && grep -q 'sbatch failed' "$WORK/nopart.err" && grep -q 'partition' "$WORK/nopart.err" ||
  fail "--sbatch-arg=--partition=nosuch: exit $rc: $(cat "$WORK/nopart.err")"
grep -q -- '--partition=nosuch' "$WORK/nopart/slurm/attempt-1/sbatch.txt" || fail "sbatch.txt"

# --retries 0: the failing run is named, the command exits 1.
export SHOAL_SWEEP_TEST_FAULTS='*-s3-*:fail-once'
rc=0
"$SWEEP" run "$f" --out "$WORK/r0" --backend slurm --retries 0 --quiet 2>"$WORK/r0.err" || rc=$?
[[ $rc == 1 ]] || fail "--retries 0 exited $rc: $(cat "$WORK/r0.err")"
id=$(basename "$WORK"/r0/runs/*-s3-*)
grep -q "$id: failed, exit status 3, attempt 1, output $WORK/r0/runs/$id" "$WORK/r0.err" ||
  fail "failed run not named: $(cat "$WORK/r0.err")"
echo PASS
