#!/usr/bin/env bash
# Real time (hardware in the loop): the physics keeps pace with the wall clock at --rate 5, step by
# step, and each fin command applies from the step after it arrives, so none is late (README). A
# tick lasts 40 ms of wall time at --rate 5 (0.2 s perception period); on a busy machine a run now
# and then has one answer come after the next tick, or one tick unanswered (a process not
# scheduled in time). So: every run keeps 5.0x, and one run in at most 3 has no command late and
# at most 1 tick missing. A controller late in every run fails.
source "$(dirname "$0")/lib.sh"
s=$SCEN/4_1_side_by_side.yaml
for attempt in 1 2 3; do
  "$BIN/shoal-run" --scenario $s --realtime --rate 5 --duration 20 --quiet --out "$WORK/$attempt" \
    > "$WORK/run$attempt.out"
  cat "$WORK/run$attempt.out"
  rc=0
  python3 - "$WORK/run$attempt.out" <<'PY' || rc=$?
import re, sys
text = open(sys.argv[1]).read()
sim, wall, rtf = map(float, re.search(r"simulated ([\d.]+) s in ([\d.]+) s wall: ([\d.]+)x", text).groups())
late, missing = map(int, re.search(r"fin commands: (\d+) late, (\d+) missing", text).groups())
cycles = sum(int(n) for n in re.findall(r"controller R\d+=(\d+)", text))
print(f"simulated {sim} s in {wall} s: {rtf}x; {late} late and {missing} missing of {cycles}")
if abs(rtf - 5.0) >= 0.25 or cycles < 2 * 100:
    print(f"FAIL: rate 5 asked, {rtf}x kept; {cycles} controller cycles (want 200 or more)")
    sys.exit(2)
sys.exit(3 if late > 0 or missing > 1 else 0)
PY
  case $rc in
    0) echo "PASS (run $attempt)"; exit 0 ;;
    3) echo "run $attempt: a fin command late, or more than 1 missing" ;;
    *) fail "real time not kept (run $attempt)" ;;
  esac
done
fail "a fin command late (or more than 1 missing) in each of 3 runs at --rate 5"
