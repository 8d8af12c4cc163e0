#!/usr/bin/env bash
# A controller killed mid-run: the sim names it, turns its fins off, keeps going to the end, and
# takes it back when it is started again. Nothing recorded before is lost.
# The kill and the restart are timed by the run's own clock, the simulated time of SHOAL_TRUTH
# on the bus, not by the wall clock: on a fast machine or a slow one, idle or loaded, they land
# at the same simulated moments, well before the end.
source "$(dirname "$0")/lib.sh"
s=$SCEN/4_3_two_followers.yaml
url='udpm://239.255.76.67:7668?ttl=0&recv_buf_size=8388608'
py=${SHOAL_VENV_PYTHON:-$BIN/../venv/bin/python3}
[[ -x $py ]] || fail "no Python with lcm at $py (make venv builds it)"
duration=400 kill_s=20 restart_s=40
# The run's clock: says "ready" once subscribed, then each simulated time given (s) as the truth
# passes it, then listens on until it is stopped (so that nothing it said is lost with it).
coproc clock { exec "$py" -u - "$url" $kill_s $restart_s <<'PY'
import sys
import lcm
from shoal import truth_t
bus = lcm.LCM(sys.argv[1])
marks = sys.argv[2:]
def on_truth(channel, data):
    t = truth_t.decode(data).utime * 1e-6
    while marks and t >= float(marks[0]):
        print(marks.pop(0))
bus.subscribe("SHOAL_TRUTH", on_truth)
print("ready")
while True:
    bus.handle_timeout(1000)
PY
}
clock_pid=$clock_PID
# until_clock WORD: waits for the clock to say WORD; fails if the clock or the sim is gone.
until_clock() {
  local line
  while :; do
    if read -r -t 1 line <&"${clock[0]}"; then
      [[ $line == "$1" ]] && return 0
      fail "the clock said '$line' where '$1' was due"
    fi
    kill -0 $clock_pid 2>/dev/null || fail "the clock (a SHOAL_TRUTH listener) exited before '$1'"
    [[ -z ${sim:-} ]] || kill -0 $sim 2>/dev/null || fail "shoal-sim exited before t = $1 s"
  done
}
until_clock ready
for id in 1 2; do "$BIN/shoal-vision" --robot $id --config $s --lcm-url "$url" > "$WORK/v$id.out" 2>&1 & done
for id in 0 1 2; do "$BIN/shoal-controller" --robot $id --scenario $s --lcm-url "$url" > "$WORK/c$id.out" 2>&1 & pids[$id]=$!; done
"$BIN/shoal-sim" --scenario $s --lockstep --duration $duration --lcm-url "$url" \
  --response-timeout 1 --no-log-images --log "$WORK/run.lcmlog" > "$WORK/sim.out" 2> "$WORK/sim.err" &
sim=$!
until_clock $kill_s
kill -9 ${pids[1]}
until_clock $restart_s
"$BIN/shoal-controller" --robot 1 --scenario $s --lcm-url "$url" > "$WORK/c1b.out" 2>&1 &
kill $clock_pid
rc=0; wait $sim || rc=$?
[[ $rc -eq 0 ]] || { cat "$WORK/sim.err"; fail "shoal-sim exited with $rc after losing a controller"; }
cat "$WORK/sim.out"
# When it was lost and when it came back, in simulated time.
lost=$(grep -o 'shoal-controller --robot 1 did not answer tick [0-9]* (t = [0-9.]* s)' "$WORK/sim.err" |
  head -n 1 | grep -o 't = [0-9.]*' | cut -c5-) || true
back=$(grep -o 'controller R1 rejoined at t = [0-9.]* s' "$WORK/sim.err" | head -n 1 |
  grep -o 't = [0-9.]*' | cut -c5-) || true
echo "robot 1's controller: killed at t >= $kill_s s, lost at t = ${lost:-?} s; restarted at t >= $restart_s s, rejoined at t = ${back:-?} s (of $duration s)"
[[ -n $lost ]] || { cat "$WORK/sim.err"; fail "the lost controller was not named"; }
[[ -n $back ]] || { cat "$WORK/sim.err"; fail "the restarted controller did not rejoin"; }
grep -q 'shoal-controller --robot 1 did not answer' "$WORK/sim.out" || fail "the run's summary does not name the lost controller"
grep -q 'controller R1 rejoined' "$WORK/sim.out" || fail "the run's summary does not tell of the rejoin"
python3 -c "import sys; sys.exit(0 if $kill_s <= $lost < $restart_s <= $back <= $duration - 10 else 1)" ||
  fail "lost at $lost s and rejoined at $back s: not within [$kill_s, $restart_s) and [$restart_s, $((duration - 10))] s"
"$BIN/shoal-log" csv "$WORK/run.lcmlog" -o "$WORK/csv" > /dev/null
last=$(tail -n 1 "$WORK/csv/truth.csv" | cut -d, -f1)
[[ $last -ge $((duration * 1000000 - 1000000)) ]] || fail "the truth stops at $last us, before the end of the run"
# Nothing lost: a truth message for every tick from the first to the last.
gaps=$(awk -F, 'NR > 1 && $3 == 0 { if (n++ && $2 != prev + 1) g++; prev = $2 } END { print g + 0 }' "$WORK/csv/truth.csv")
[[ $gaps -eq 0 ]] || fail "the truth misses ticks ($gaps gaps)"
# Robot 1 drove again after its return, to the end of the run.
r1_last=$(awk -F, '$3 == 1 { t = $1 } END { print t + 0 }' "$WORK/csv/fins.csv")
[[ $r1_last -ge $((duration * 1000000 - 1000000)) ]] ||
  fail "robot 1's last fin command is at $r1_last us, before the end of the run"
echo "PASS"
