#!/usr/bin/env bash
# Real time (hardware in the loop): the physics keeps pace with the wall clock at --rate, step by
# step, and each fin command applies from the step after it arrives, so none is late.
source "$(dirname "$0")/lib.sh"
s=$SCEN/4_1_side_by_side.yaml
"$BIN/shoal-run" --scenario $s --realtime --rate 5 --duration 20 --quiet --out "$WORK" \
  > "$WORK/run.out"
cat "$WORK/run.out"
python3 - "$WORK/run.out" <<'PY' || fail "real time not kept, or commands late"
import re, sys
text = open(sys.argv[1]).read()
sim, wall, rtf = map(float, re.search(r"simulated ([\d.]+) s in ([\d.]+) s wall: ([\d.]+)x", text).groups())
late, missing = map(int, re.search(r"fin commands: (\d+) late, (\d+) missing", text).groups())
cycles = sum(int(n) for n in re.findall(r"controller R\d+=(\d+)", text))
print(f"simulated {sim} s in {wall} s: {rtf}x; {late} late and {missing} missing of {cycles}")
assert abs(rtf - 5.0) < 0.25, f"rate 5 asked, {rtf}x kept"
assert cycles >= 2 * 100, "too few controller cycles"
assert late + missing <= 2, f"{late} late, {missing} missing"
PY
echo "PASS"
