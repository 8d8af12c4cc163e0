#!/usr/bin/env bash
# Replay both ways: shoal-log replay feeds the logged images through the vision and controller
# cores; lcm-logplayer feeds the log to standalone shoal-vision and shoal-controller processes.
# Both reproduce the logged estimates and fin commands exactly.
source "$(dirname "$0")/lib.sh"
s=$SCEN/4_1_side_by_side.yaml
"$BIN/shoal-run" --scenario $s --duration 12 --quiet --out "$WORK" --log "$WORK/run.lcmlog"
"$BIN/shoal-log" replay "$WORK/run.lcmlog" || fail "in-process replay differs"
url='udpm://239.255.76.67:7669?ttl=0&recv_buf_size=8388608'
lcm-logger --lcm-url="$url" "$WORK/replayed.lcmlog" > /dev/null 2>&1 &
logger=$!
# lcm-logplayer plays every channel onto one bus: the processes take their inputs from there.
"$BIN/shoal-vision" --robot 1 --config $s --lcm-url "$url" --robot-bus shared > "$WORK/v.out" 2>&1 &
vision=$!
"$BIN/shoal-controller" --robot 0 --scenario $s --lcm-url "$url" --robot-bus shared > "$WORK/c0.out" 2>&1 &
c0=$!
"$BIN/shoal-controller" --robot 1 --scenario $s --lcm-url "$url" --robot-bus shared > "$WORK/c1.out" 2>&1 &
c1=$!
sleep 3  # every process subscribed, even on a loaded machine
# Sensors only (the processes make the rest); slowly enough that nothing is dropped.
lcm-logplayer -s 1 -e 'SHOAL_R[0-9]+_(CAM_LEFT|CAM_RIGHT|DEPTH)' -l "$url" "$WORK/run.lcmlog"
sleep 3
kill $vision $c0 $c1 2>/dev/null || true
wait $vision $c0 $c1 2>/dev/null || true
kill -INT $logger; wait $logger 2>/dev/null || true
"$BIN/shoal-log" compare "$WORK/run.lcmlog" "$WORK/replayed.lcmlog" \
  --channels 'SHOAL_R[0-9]+_(LEADER|FINS)' || fail "the standalone processes did not reproduce the log"
echo "PASS"
