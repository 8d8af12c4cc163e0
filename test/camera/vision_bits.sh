#!/usr/bin/env bash
# The simulator's camera images through shoal-camera reach shoal-vision as the sim's own do:
# shoal-sim --snapshot writes robot 1's two images at several times of a paper scenario (4.1),
# shoal-camera plays them as image sequences onto robot 1's camera bus, shoal-vision (a separate
# process, as on the robot) estimates, and a recorder keeps the bus. camera_vision_check then
# feeds the same images to the vision node in process as the sim sends them and compares the
# estimates bit for bit; it also checks that the leader was seen in most cycles, that the log
# does not match the images swapped or turned (so a wrong camera would fail), and that when the
# sequence ended the vision reported the leader unseen. Then the same run with --left and --right
# exchanged must fail the comparison: the whole check can fail.
# Usage: vision_bits.sh CHECK (the camera_vision_check tool)
source "$(dirname "$0")/../e2e/lib.sh"
CHECK=${1:?usage: vision_bits.sh CAMERA_VISION_CHECK}
s=$SCEN/4_1_side_by_side.yaml
robot=1
url='udpm://239.255.76.67:7683?ttl=0&recv_buf_size=4194304'
mkdir -p "$WORK/seq"
i=0
for t in 0 2 4 6 8 10 12 14 16 18; do
  "$BIN/shoal-sim" --scenario $s --snapshot "$WORK/snap$t" --at $t --perception analytic > /dev/null 2>&1 \
    || fail "shoal-sim --snapshot --at $t"
  printf -v n '%04d' $i
  cp "$WORK/snap$t/R${robot}_left.png" "$WORK/seq/left_$n.png"
  cp "$WORK/snap$t/R${robot}_right.png" "$WORK/seq/right_$n.png"
  i=$((i + 1))
done

# run NAME LEFT RIGHT: the sequences through shoal-camera to shoal-vision, recorded in NAME.lcmlog.
run() {
  local name=$1 left=$2 right=$3
  lcm-logger --lcm-url="$url" "$WORK/$name.lcmlog" > /dev/null 2>&1 &
  local logger=$!
  "$BIN/shoal-vision" --robot $robot --config $s --lcm-url "$url" > "$WORK/$name.vision" 2>&1 &
  local vision=$!
  sleep 2  # the vision and the logger subscribed, even on a loaded machine
  local rc=0
  timeout 60 "$BIN/shoal-camera" --robot $robot --scenario $s --lcm-url "$url" \
    --left "$left" --right "$right" > "$WORK/$name.camera" 2>&1 || rc=$?
  [[ $rc -eq 0 ]] || fail "$name: shoal-camera exit status $rc: $(cat "$WORK/$name.camera")"
  grep -q "ended after $i frames" "$WORK/$name.camera" \
    || fail "$name: the end of the sequence is not named: $(cat "$WORK/$name.camera")"
  sleep 1.5  # the vision reports the stop of the images 0.6 s after the last
  kill -TERM $vision
  wait $vision || fail "$name: shoal-vision failed: $(cat "$WORK/$name.vision")"
  kill -INT $logger
  wait $logger 2> /dev/null || true
}

run camera "$WORK/seq/left_%04d.png" "$WORK/seq/right_%04d.png"
"$CHECK" compare "$WORK/camera.lcmlog" $robot "$WORK/seq/left_%04d.png" "$WORK/seq/right_%04d.png" $s \
  || fail "the estimates through shoal-camera differ from the sim path's"

# The control: a camera with its sides exchanged must be caught (status 1: they differ).
run swapped "$WORK/seq/right_%04d.png" "$WORK/seq/left_%04d.png"
rc=0
"$CHECK" compare "$WORK/swapped.lcmlog" $robot "$WORK/seq/left_%04d.png" "$WORK/seq/right_%04d.png" $s \
  2> "$WORK/swapped.check" || rc=$?
[[ $rc -eq 1 ]] || fail "swapped cameras: the comparison gave status $rc, want 1 (differ): $(cat "$WORK/swapped.check")"
echo "ok: swapped cameras caught: $(head -1 "$WORK/swapped.check")"
echo "PASS"
