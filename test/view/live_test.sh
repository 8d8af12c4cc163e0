#!/usr/bin/env bash
# The live viewer: beside a real-time hexagon run (shoal-run --realtime --view) half the poses it
# shows reach it within 0.15 s of being published (the median), and every one within 1 s; joining
# a lockstep run late, leaving it (SIGTERM) and dying in it (SIGKILL) changes nothing: the run's
# truth equals the in-process run's, bit for bit.
source "$(dirname "$0")/../e2e/lib.sh"
s=$SCEN/5_2_hexagon.yaml
port=$((20000 + RANDOM % 20000))

# 1. Real time, the viewer started by shoal-run before the first message.
"$BIN/shoal-run" --scenario $s --realtime --duration 20 --quiet --view --view-port $port \
  --out "$WORK/rt" > "$WORK/rt.out" 2>&1 || { cat "$WORK/rt.out"; fail "shoal-run --realtime --view failed"; }
cat "$WORK/rt.out" "$WORK"/rt/*.procs/shoal-view.log
stats=$(ls "$WORK"/rt/*.procs/viewer.json)
cat "$stats"
grep -q "viewer at http://127.0.0.1:$port" "$WORK/rt.out" || fail "shoal-run did not print the viewer's URL"
# About 230 poses are shown on a quiet machine; one that falls behind skips to the newest, so fewer
# under load (77-106 with two busy processes beside the run): 50 is enough for the lag figures.
[[ $(json "$stats" "m['truth_logged']") -ge 50 ]] || fail "the viewer showed too few poses ($(json "$stats" "m['truth_logged']"))"
[[ $(json "$stats" "m['camera_buses']") == "[1, 2, 3, 4, 5, 6]" ]] || fail "the viewer did not join the six camera buses"
# The frames come through shared memory (shoal-run's default) and the viewer reads them out of it
# (it shows the latest of each camera, so fewer than the run made when it falls behind).
[[ $(json "$stats" "m['shm_errors']") == "{}" ]] || fail "the viewer could not read the frames: $(json "$stats" "m['shm_errors']")"
[[ $(json "$stats" "m['images']") -ge 20 ]] || fail "the viewer showed $(json "$stats" "m['images']") camera images"
echo "real time: camera images shown $(json "$stats" "m['images']"), $(json "$stats" "m['shm_stale']") frames gone before they were read"
# The median is 0.02-0.05 s on a 2-core machine, up to 0.12 s with two busy processes beside the
# run; the slowest pose, up to 0.94 s then. (A viewer that falls behind skips to the newest pose, so
# a stall shows in the max only.)
python3 -c "import json,sys; m=json.load(open(sys.argv[1])); sys.exit(0 if m['lag_median_s'] <= 0.15 else 1)" "$stats" \
  || fail "the poses took $(json "$stats" "round(m['lag_median_s'], 4)") s to reach the viewer (median; want 0.15 s at most)"
python3 -c "import json,sys; m=json.load(open(sys.argv[1])); sys.exit(0 if m['lag_max_s'] < 1.0 else 1)" "$stats" \
  || fail "a pose took $(json "$stats" "m['lag_max_s']") s to reach the viewer"
echo "real time: poses shown $(json "$stats" "m['truth_logged']"), lag median $(json "$stats" "round(m['lag_median_s'], 4)") s, max $(json "$stats" "round(m['lag_max_s'], 4)") s"

# 2. Lockstep: the viewer joins late, leaves, joins again and is killed. The run (about 100x real
# time) lasts long enough for a viewer starting under load to join it.
url='udpm://239.255.76.67:7668?ttl=0&recv_buf_size=8388608'
"$BIN/shoal-run" --scenario $s --duration 1000 --quiet --lcm-url "$url" --out "$WORK/ls" \
  > "$WORK/ls.out" 2>&1 &
run=$!
log=$WORK/ls/5_2_hexagon-seed1.lcmlog
for _ in $(seq 300); do [[ $(stat -c %s "$log" 2>/dev/null || echo 0) -gt 2000000 ]] && break; sleep 0.05; done
kill -0 $run 2>/dev/null || fail "the run ended before the viewer joined"
"$BIN/shoal-view" live --lcm-url "$url" --port $port --stats "$WORK/v1.json" > "$WORK/v1.out" 2>&1 &
v=$!
# Until it has joined (Python and Rerun load first, slowly on a loaded machine), then 2 s more.
for _ in $(seq 600); do grep -q "joined" "$WORK/v1.out" 2>/dev/null && break; sleep 0.1; done
grep -q "joined" "$WORK/v1.out" || { cat "$WORK/v1.out"; fail "the late viewer did not join within 60 s"; }
kill -0 $run 2>/dev/null || fail "the run ended before the viewer joined"
sleep 2
kill -TERM $v; wait $v || fail "the viewer did not leave cleanly on SIGTERM"
"$BIN/shoal-view" live --lcm-url "$url" --port $port > "$WORK/v2.out" 2>&1 &
v=$!
sleep 1
kill -KILL $v; wait $v 2>/dev/null || true
pkill -KILL -f "web-viewer-port $port" || true   # the killed viewer's Rerun server
wait $run || { cat "$WORK/ls.out"; fail "the lockstep run failed with a viewer coming and going"; }
cat "$WORK/v1.out"; cat "$WORK/v1.json"
[[ $(json "$WORK/v1.json" "m['truth_logged']") -ge 1 ]] || fail "the late viewer showed nothing"
"$BIN/shoal-sim" --scenario $s --duration 1000 --in-process --quiet --log "$WORK/inproc.lcmlog" > /dev/null
"$BIN/shoal-log" compare "$WORK/inproc.lcmlog" "$log" --channels 'SHOAL_TRUTH' \
  || fail "the run's truth changed with the viewer attached"
echo PASS
