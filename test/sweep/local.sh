#!/usr/bin/env bash
# shoal-sweep run --backend local: a small study end to end (manifest, status and metrics files,
# results, plot), the log choices (none: no log; truth: no camera images; all: images), lockstep
# runs each in a private namespace giving the in-process metrics, --retries 0 naming the failed
# run, and a finished study running nothing.
source "$(dirname "$0")/lib.sh"

# A rendered study, three ways of logging.
for log in none truth all; do
  f=$(sweep_file "logs_$log" $log in-process rendered 2 6)
  "$SWEEP" run "$f" --out "$WORK/$log" --quiet || fail "run (log: $log)"
  n=$(py "len(glob.glob(sys.argv[1] + '/runs/*/metrics.json'))" "$WORK/$log")
  [[ $n == 2 ]] || fail "log $log: $n metrics files, want 2"
done
[[ -z $(ls "$WORK"/none/runs/*/log.lcmlog 2>/dev/null) ]] || fail "log: none kept a log"
for log in truth all; do
  for l in "$WORK"/$log/runs/*/log.lcmlog; do
    "$PY" test/sweep/lcm_channels.py "$l" > "$l.channels" || fail "unreadable log $l"
    grep -q '^SHOAL_TRUTH ' "$l.channels" || fail "$l: no SHOAL_TRUTH"
    if [[ $log == truth ]]; then
      ! grep -q '_CAM_' "$l.channels" || fail "log: truth recorded camera images: $(cat "$l.channels")"
    else
      grep -q '_CAM_LEFT ' "$l.channels" || fail "log: all has no camera images"
    fi
  done
done
# The same in lockstep (the images go to the vision process over the bus, not to the log).
f=$(sweep_file lock_truth truth lockstep rendered 1 3)
"$SWEEP" run "$f" --out "$WORK/lock_truth" --quiet || fail "lockstep rendered run: $(cat "$WORK"/lock_truth/runs/*/stderr.txt)"
l=$(echo "$WORK"/lock_truth/runs/*/log.lcmlog)
"$PY" test/sweep/lcm_channels.py "$l" > "$l.channels" || fail "unreadable log $l"
grep -q '_LEADER ' "$l.channels" || fail "lockstep log: no leader estimates: $(cat "$l.channels")"
! grep -q '_CAM_' "$l.channels" || fail "lockstep log: truth recorded camera images"
# The log choice changes what is kept, not the results.
py "[json.load(open(f))['followers'] for f in sorted(glob.glob(sys.argv[1] + '/runs/*/metrics.json'))] == [json.load(open(f))['followers'] for f in sorted(glob.glob(sys.argv[2] + '/runs/*/metrics.json'))]" \
  "$WORK/none" "$WORK/all" | grep -qx True || fail "metrics differ between log: none and log: all"

# An analytic study with a swept key: files, ids, results, plot.
f=$(sweep_file study truth in-process analytic 3 8 'set: {followers.*.controller.slot.lateral_m: [0.15, 0.3]}')
"$SWEEP" run "$f" --out "$WORK/study" -j 2 --quiet || fail "run study"
[[ $(wc -l < "$WORK/study/manifest.jsonl") == 6 ]] || fail "manifest lines"
py "all(json.load(open(d + '/status.json'))['state'] == 'done' and os.path.exists(d + '/metrics.json') and os.path.exists(d + '/log.lcmlog') for d in glob.glob(sys.argv[1] + '/runs/*'))" "$WORK/study" | grep -qx True || fail "run files"
py "[r['run_id'] for r in map(json.loads, open(sys.argv[1] + '/manifest.jsonl'))] == [r['run_id'] for r in csv.DictReader(open(sys.argv[1] + '/results.csv'))]" "$WORK/study" | grep -qx True || fail "results.csv rows do not match the manifest"
py "sorted({r['followers.*.controller.slot.lateral_m'] for r in csv.DictReader(open(sys.argv[1] + '/results.csv'))})" "$WORK/study" | grep -qx "\['0.15', '0.3'\]" || fail "swept column"
py "all(float(r['f1.dist_leader_mean_m']) > 0 and r['collisions'] != '' and float(r['real_time_factor']) > 0 for r in csv.DictReader(open(sys.argv[1] + '/results.csv')))" "$WORK/study" | grep -qx True || fail "metric columns"
# The slot's lateral distance reached the scenario: every run's metrics report its own.
py "all(abs(float(r['f1.slot_lateral_m']) - float(r['followers.*.controller.slot.lateral_m'])) < 1e-9 for r in csv.DictReader(open(sys.argv[1] + '/results.csv')))" "$WORK/study" | grep -qx True || fail "swept value not applied"
"$SWEEP" plot "$WORK/study" -o "$WORK/study.png" --metric f1.dist_slot_mean_m --metric f1.dist_leader_mean_m >/dev/null || fail plot
py "open(sys.argv[1], 'rb').read(8) == b'\x89PNG\r\n\x1a\n'" "$WORK/study.png" | grep -qx True || fail "plot wrote no PNG"
! "$SWEEP" plot "$WORK/study" -o "$WORK/x.png" --metric nosuch 2>"$WORK/err" || fail "plot of an unknown metric succeeded"
grep -q "no column 'nosuch'" "$WORK/err" || fail "plot error: $(cat "$WORK/err")"
# Ids are stable: expanding again gives the same manifest.
cp "$WORK/study/manifest.jsonl" "$WORK/manifest.before"
"$SWEEP" run "$f" --out "$WORK/study" 2>"$WORK/again.err" || fail "rerun"
cmp -s "$WORK/manifest.before" "$WORK/study/manifest.jsonl" || fail "manifest changed on rerun"
grep -q '6 runs, 0 to run' "$WORK/again.err" || fail "finished study ran again: $(cat "$WORK/again.err")"
grep -q 'done     6' <<<"$("$SWEEP" status "$WORK/study")" || fail "status: $("$SWEEP" status "$WORK/study")"

# Lockstep runs (separate processes on a bus each in its own namespace) give the in-process
# metrics, two at a time.
f=$(sweep_file lockstep none lockstep analytic 2 6)
"$SWEEP" run "$f" --out "$WORK/lockstep" -j 2 --quiet || fail "lockstep run: $(cat "$WORK"/lockstep/runs/*/stderr.txt)"
f=$(sweep_file inproc none in-process analytic 2 6)
"$SWEEP" run "$f" --out "$WORK/inproc" -j 2 --quiet || fail "in-process run"
py "[json.load(open(f))['followers'] for f in sorted(glob.glob(sys.argv[1] + '/runs/*/metrics.json'))] == [json.load(open(f))['followers'] for f in sorted(glob.glob(sys.argv[2] + '/runs/*/metrics.json'))]" \
  "$WORK/lockstep" "$WORK/inproc" | grep -qx True || fail "lockstep and in-process metrics differ"

# --retries 0: a run that fails once makes the command fail, naming it.
f=$(sweep_file retry0 none in-process analytic 3 4)
rc=0
SHOAL_SWEEP_TEST_FAULTS='*-s1-*:fail-once' "$SWEEP" run "$f" --out "$WORK/retry0" --retries 0 \
  --quiet 2>"$WORK/retry0.err" || rc=$?
[[ $rc == 1 ]] || fail "--retries 0 with a failing run exited $rc"
id=$(basename "$WORK"/retry0/runs/*-s1-*)
grep -q "$id: failed, exit status 3, attempt 1, output $WORK/retry0/runs/$id" "$WORK/retry0.err" ||
  fail "the failed run is not named: $(cat "$WORK/retry0.err")"
grep -q 'failed   1' <<<"$("$SWEEP" status "$WORK/retry0")" || fail "status after a failure"
# With a retry it completes, the failed run at attempt 2, its first attempt's files kept.
SHOAL_SWEEP_TEST_FAULTS='*-s1-*:fail-once' "$SWEEP" run "$f" --out "$WORK/retry0" --quiet || fail "rerun after a failure"
[[ $(status_of "$WORK/retry0" "$id" attempt) == 2 ]] || fail "not attempt 2"
[[ -f $WORK/retry0/runs/$id/status.attempt1.json ]] || fail "first attempt's status lost"
echo "PASS"
