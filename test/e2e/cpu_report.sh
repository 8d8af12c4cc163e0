#!/usr/bin/env bash
# shoal-run reports where the loop's CPU time went: the sim's own, each vision's and each
# controller's from the loop's start to its end (their start-up and exit are not counted), in
# one line and in DIR/<run>.procs/cpu.tsv.
source "$(dirname "$0")/lib.sh"
s=$SCEN/5_2_hexagon.yaml
# Robot 3's controller spends 1 s of CPU before it starts, as a slow start-up would: that is
# before the loop, and not in its figure.
slow="python3 -c \"import os, time
t = time.process_time()
while time.process_time() - t < 1.0: pass
e = os.environ
os.execv('$BIN/shoal-controller', ['shoal-controller', '--robot', '3', '--scenario', e['SHOAL_SCENARIO'],
         '--lcm-url', e['SHOAL_LCM_URL'], '--robot-bus', e['SHOAL_ROBOT_BUS'], '--seed', e['SHOAL_SEED']])\""
# Robot 4's is a shell that runs shoal-controller, then spends 1 s of CPU once it has left (a
# slow exit): after the loop, and not in its figure either.
burn="python3 -c \"import time
t = time.process_time()
while time.process_time() - t < 1.0: pass\""
late="$BIN/shoal-controller --robot 4 --scenario \$SHOAL_SCENARIO --lcm-url \$SHOAL_LCM_URL \
--robot-bus \$SHOAL_ROBOT_BUS --seed \$SHOAL_SEED && $burn"
"$BIN/shoal-run" --scenario $s --duration 20 --perception rendered --quiet --out "$WORK" \
  --controller "3=$slow" --controller "4=$late" >"$WORK/out.txt" 2>&1 ||
  { cat "$WORK/out.txt"; fail "the run failed"; }
line=$(grep '^shoal-run: CPU time in the loop' "$WORK/out.txt") || { cat "$WORK/out.txt"; fail "no CPU line"; }
echo "$line"
tsv=$(ls "$WORK"/*.procs/cpu.tsv)
python3 - "$tsv" "$line" <<'PY'
import csv, re, sys
rows = list(csv.DictReader(open(sys.argv[1]), delimiter="\t"))
m = re.search(r"\(([\d.]+) s wall, (\d+) cores\): shoal-sim ([\d.]+) s, (\d+) visions ([\d.]+) s, "
              r"(\d+) controllers ([\d.]+) s; ([\d.]+) of \d+ cores busy", sys.argv[2])
assert m, "the CPU line does not parse"
wall, cores, sim, nv, vis, nc, ctl, busy = (float(x) for x in m.groups())
roles = [r["role"] for r in rows]
assert roles.count("sim") == 1 and roles.count("vision") == 6 and roles.count("controller") == 7, roles
cpu = {r["process"]: float(r["cpu_s"]) for r in rows}
assert (nv, nc) == (6, 7), (nv, nc)
# The line sums the file.
for role, total in (("vision", vis), ("controller", ctl)):
    s = sum(float(r["cpu_s"]) for r in rows if r["role"] == role)
    assert abs(s - total) < 0.011, (role, s, total)
assert abs(sim + vis + ctl - busy * wall) < 0.02 * wall + 0.01, (sim, vis, ctl, busy, wall)
# Every process worked in the loop, none more than the cores allow.
for name, c in cpu.items():
    assert 0 < c <= cores * wall + 0.01, (name, c, wall)
others = max(c for n, c in cpu.items() if n.startswith("shoal-controller"))
for robot, what in ((3, "start-up"), (4, "exit")):
    own = [n for n in cpu if n.startswith(f"controller R{robot}")]
    assert len(own) == 1, cpu.keys()
    # Its second of start-up or exit is not the loop's: it spent about what the others did.
    assert cpu[own[0]] < 0.5, (what, cpu[own[0]])
    print(f"robot {robot}'s controller: {cpu[own[0]]:.3f} s in the loop with a 1 s {what}; "
          f"the other controllers at most {others:.3f} s")
PY
# Every shoal-controller leaves on the final tick: in lockstep none has a cycle still waiting then
# (with the paper's clocks most robots are not due at the last stop).
for f in "$WORK"/*.procs/shoal-controller_R*.log; do
  left=$(sed -n 's/.*, left \([0-9.]*\) s after the final tick.*/\1/p' "$f")
  [ -n "$left" ] || { cat "$f"; fail "$f: no exit line"; }
  python3 -c "import sys; sys.exit(0 if $left < 0.5 else 1)" ||
    fail "$(basename "$f"): left $left s after the final tick (waited for a timeout)"
done
# Robot 4's shell is still busy after the final tick, so shoal-run cannot say that the robots'
# processes have gone: the sim reads the bus into the log for its full 0.2 s.
drain=$(report_drain "$WORK"/*.procs/sim.report)
echo "drain after the final tick: $drain"
case "$drain" in
  *" full-time") ;;
  *) fail "the drain ended before robot 4's process had gone: $drain" ;;
esac
echo "PASS"
