#!/usr/bin/env bash
# In process and lockstep over LCM with separate processes give the same bits for the same
# scenario and seed, however the machine is loaded: the truth and every robot's sensor and command
# streams; and the same run repeated gives the same log apart from wall-clock fields.
# The run draws on its seed wherever shoal does: random starts, each robot's own jittered clock
# (the reference profile's Gaussian clocks), its visual range (analytic), the cameras' sensor
# noise and the depth sensor's noise. Another seed must give another truth, and the noise must
# show in the streams, so that a run the seed does not reach cannot pass for one it does.
source "$(dirname "$0")/lib.sh"
perception=${1:-rendered}
case $perception in
  rendered) streams='FINS|LEADER|BLOBS|DEPTH|CAM_LEFT|CAM_RIGHT' ;;
  analytic) streams='FINS|LEADER|DEPTH|LED_RAYS' ;;
  *) fail "usage: equivalence.sh rendered|analytic (got '$perception')" ;;
esac
s=$SCEN/5_2_hexagon.yaml
seed=3
noise=(--set=sim.render.noise_std=4 --set=sim.physics.depth_noise_std_m=0.002)
run=(--scenario $s --duration 60 --perception $perception --profile reference --quiet)
# Two busy processes beside every run: the same bits on a loaded machine.
busy=()
for _ in 1 2; do sh -c 'while :; do :; done' & busy+=($!); done
compare() { "$BIN/shoal-log" compare "$@"; }
# differ A B CHANNELS WHAT: the channels must differ from their first message on (not in their
# counts alone, nor only as a later consequence).
differ() {
  local out
  if out=$(compare "$1" "$2" --channels "$3"); then fail "$4: the logs are identical"; fi
  echo "$4: $out"
  [[ $out == *"DIFFERENT: message 0 of "* ]] || fail "$4: $out"
}

"$BIN/shoal-sim" "${run[@]}" "${noise[@]}" --seed $seed --in-process --log "$WORK/inproc.lcmlog"
"$BIN/shoal-run" "${run[@]}" "${noise[@]}" --seed $seed --out "$WORK" --log "$WORK/lockstep1.lcmlog"
compare "$WORK/inproc.lcmlog" "$WORK/lockstep1.lcmlog" --channels SHOAL_TRUTH ||
  fail "in-process and lockstep truth differ"
compare "$WORK/inproc.lcmlog" "$WORK/lockstep1.lcmlog" --channels "SHOAL_R[0-9]+_($streams)" ||
  fail "in-process and lockstep sensor or command streams differ"
"$BIN/shoal-run" "${run[@]}" "${noise[@]}" --seed $seed --out "$WORK" --log "$WORK/lockstep2.lcmlog"
compare "$WORK/lockstep1.lcmlog" "$WORK/lockstep2.lcmlog" ||
  fail "two lockstep runs with the same seed differ"

# The seed reaches the run: another seed, another truth.
"$BIN/shoal-sim" "${run[@]}" "${noise[@]}" --seed $((seed + 1)) --in-process --log "$WORK/seed2.lcmlog"
differ "$WORK/inproc.lcmlog" "$WORK/seed2.lcmlog" SHOAL_TRUTH "another seed"
# The noise is on: each noise alone changes its stream from the first message on.
short=(--scenario $s --duration 1 --perception $perception --profile reference --quiet --seed $seed)
"$BIN/shoal-sim" "${short[@]}" --in-process --log "$WORK/quiet.lcmlog"
"$BIN/shoal-sim" "${short[@]}" "${noise[1]}" --in-process --log "$WORK/depth_noise.lcmlog"
differ "$WORK/quiet.lcmlog" "$WORK/depth_noise.lcmlog" 'SHOAL_R[0-9]+_DEPTH' "the depth noise"
if [[ $perception == rendered ]]; then
  "$BIN/shoal-sim" "${short[@]}" "${noise[0]}" --in-process --log "$WORK/image_noise.lcmlog"
  differ "$WORK/quiet.lcmlog" "$WORK/image_noise.lcmlog" 'SHOAL_R[0-9]+_CAM_(LEFT|RIGHT)' "the image noise"
fi
kill "${busy[@]}"
echo "PASS"
