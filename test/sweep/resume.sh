#!/usr/bin/env bash
# Resume: `shoal-sweep run` killed midway (SIGKILL: no chance to tidy up; then SIGTERM, as
# Ctrl-C or kill does) and run again finishes the study without rerunning finished runs: their
# status files keep attempt 1 and their modification times. The killed runs leave no process:
# the hanging run's own (the pid its status names, checked in /proc) is gone.
source "$(dirname "$0")/lib.sh"
source "$(dirname "$0")/child.sh"
hang='sleep 100000'  # the command line of a run hanging by SHOAL_SWEEP_TEST_FAULTS
f=$(sweep_file resume none in-process analytic 12 20)
D=$WORK/resume
snapshot() { py "sorted((os.path.basename(os.path.dirname(s)), os.stat(s).st_mtime_ns, json.load(open(s))['attempt']) for s in glob.glob(sys.argv[1] + '/runs/*/status.json') if json.load(open(s))['state'] == 'done')" "$D"; }
wait_running() {  # wait_running RUN_GLOB: until that run is running and 4 others are done
  for _ in $(seq 300); do
    if [[ $(status_of "$D" "$1" state 2>/dev/null) == running &&
          $(py "sum(json.load(open(s))['state'] == 'done' for s in glob.glob(sys.argv[1] + '/runs/*/status.json'))" "$D") -ge 4 ]]; then
      return 0
    fi
    sleep 0.1
  done
  fail "$1 never ran"
}
for sig in KILL TERM; do
  s=$([[ $sig == KILL ]] && echo 5 || echo 9)
  SHOAL_SWEEP_TEST_FAULTS="*-s$s-*:hang-once" "$SWEEP" run "$f" --out "$D" -j 2 --quiet &
  sp=$!
  bg_pids+=($sp)
  wait_running "*-s$s-*"
  child=$(run_child "$D" "*-s$s-*" "$hang")
  kill -$sig $sp
  rc=0
  wait $sp 2>/dev/null || rc=$?
  before=$(snapshot)
  [[ $sig == KILL || $rc == 143 ]] || fail "SIGTERM: exit $rc, want 143"
  gone_within "$child" "$hang" "SIG$sig"
  st=$("$SWEEP" status "$D")
  grep -q 'killed   [12]$' <<<"$st" || fail "SIG$sig: status does not show the killed run: $st"
  ! grep -q 'running' <<<"$st" || fail "SIG$sig: status shows a run running: $st"
  n_before=$(py "len($before)")
  # Run again: the study completes; what had finished is untouched.
  "$SWEEP" run "$f" --out "$D" -j 2 2>"$WORK/resume.err" || fail "resume after SIG$sig"
  grep -q "12 runs, $((12 - n_before)) to run" "$WORK/resume.err" ||
    fail "SIG$sig: resume ran more than the unfinished runs: $(head -1 "$WORK/resume.err")"
  py "set($before) <= set($(snapshot))" | grep -qx True || fail "SIG$sig: a finished run was rerun"
  [[ $(status_of "$D" "*-s$s-*" attempt) == 2 ]] || fail "SIG$sig: the killed run is not at attempt 2"
  [[ $(py "len(glob.glob(sys.argv[1] + '/runs/*/metrics.json'))" "$D") == 12 ]] || fail "not 12 metrics"
  [[ $sig == KILL ]] && rm -rf "$D"
done
echo PASS
