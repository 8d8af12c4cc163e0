#!/usr/bin/env bash
# In process and lockstep over LCM with separate processes give the same truth trajectory, bit
# for bit, for the same scenario and seed; and the same run repeated gives the same log apart
# from wall-clock fields.
source "$(dirname "$0")/lib.sh"
perception=${1:-rendered}
s=$SCEN/4_3_two_followers.yaml
"$BIN/shoal-sim" --scenario $s --in-process --duration 15 --perception $perception --quiet \
  --log "$WORK/inproc.lcmlog"
"$BIN/shoal-run" --scenario $s --duration 15 --perception $perception --quiet --out "$WORK" \
  --log "$WORK/lockstep1.lcmlog"
"$BIN/shoal-log" compare "$WORK/inproc.lcmlog" "$WORK/lockstep1.lcmlog" --channels SHOAL_TRUTH ||
  fail "in-process and lockstep truth differ"
"$BIN/shoal-log" compare "$WORK/inproc.lcmlog" "$WORK/lockstep1.lcmlog" \
  --channels 'SHOAL_R[0-9]+_(FINS|LEADER|BLOBS|DEPTH|CAM_LEFT|CAM_RIGHT|LED_RAYS)' ||
  fail "in-process and lockstep sensor or command streams differ"
"$BIN/shoal-run" --scenario $s --duration 15 --perception $perception --quiet --out "$WORK" \
  --log "$WORK/lockstep2.lcmlog"
"$BIN/shoal-log" compare "$WORK/lockstep1.lcmlog" "$WORK/lockstep2.lcmlog" ||
  fail "two lockstep runs with the same seed differ"
echo "PASS"
