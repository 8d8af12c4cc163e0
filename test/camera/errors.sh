#!/usr/bin/env bash
# shoal-camera's failures, each a clear message naming the camera and its source with a non-zero
# exit, never a crash or a hang: a missing device, files that do not decode, a switch command
# that fails, one device for both sides without a switch, an image that breaks a sequence. A
# sequence that ends is named and ends the process with status 0 after its last whole cycle, and
# shoal-vision, which got its images, then reports the leader unseen and still stops when told.
# Usage: errors.sh CHECK (the camera_vision_check tool)
source "$(dirname "$0")/../e2e/lib.sh"
CHECK=${1:?usage: errors.sh CAMERA_VISION_CHECK}
url='udpm://239.255.76.67:7681?ttl=0&recv_buf_size=4194304'

# expect_failure NAME TEXT ARGS...: shoal-camera ARGS exits 1 within 20 s naming TEXT on stderr.
expect_failure() {
  local name=$1 text=$2
  shift 2
  local rc=0
  timeout 20 ${SHOAL_EMULATOR:-} "$BIN/shoal-camera" --robot 1 --lcm-url "$url" "$@" > "$WORK/$name.out" 2> "$WORK/$name.err" || rc=$?
  [[ $rc -eq 124 ]] && fail "$name: shoal-camera hung"
  [[ $rc -eq 1 ]] || fail "$name: exit status $rc, want 1 ($(cat "$WORK/$name.err"))"
  grep -qF -- "$text" "$WORK/$name.err" || fail "$name: stderr does not name $text: $(cat "$WORK/$name.err")"
  grep -q 'Segmentation\|Aborted\|terminate called' "$WORK/$name.err" && fail "$name: crashed"
  echo "ok: $name: $(head -1 "$WORK/$name.err")"
}

# frames PATTERN N [VALUE]: N grey PGM frames of 256 x 192, every pixel VALUE (default 0).
frames() {
  python3 - "$@" <<'PY'
import sys
pattern, n = sys.argv[1], int(sys.argv[2])
value = int(sys.argv[3]) if len(sys.argv) > 3 else 0
for i in range(n):
    with open(pattern % i, "wb") as f:
        f.write(b"P5\n256 192\n255\n" + bytes([value]) * (256 * 192))
PY
}

expect_failure missing_device /dev/video99 --left /dev/video99 --right /dev/video98
expect_failure missing_index /dev/video97 --left 97 --right 96
head -c 4096 /dev/urandom > "$WORK/garbage.mp4"
frames "$WORK/ok_%04d.pgm" 3
expect_failure garbage_video "$WORK/garbage.mp4" --left "$WORK/ok_%04d.pgm" --right "$WORK/garbage.mp4"
echo "not an image" > "$WORK/bad_0000.pgm"
expect_failure garbage_sequence "$WORK/bad_0000.pgm" --left "$WORK/bad_%04d.pgm" --right "$WORK/ok_%04d.pgm"
expect_failure missing_sequence "$WORK/none_0000.png" --left "$WORK/ok_%04d.pgm" --right "$WORK/none_%04d.png"
expect_failure one_device_no_switch /dev/video0 --left /dev/video0 --right 0
# A switch that fails is named with its argument: the right camera is switched to first.
expect_failure failing_switch "switch command 'false right' failed: exit status 1" \
  --left "$WORK/ok_%04d.pgm" --right "$WORK/ok_%04d.pgm" --switch false
# An image that does not decode in the middle of a sequence stops it, named.
frames "$WORK/mid_%04d.pgm" 2
echo "broken" > "$WORK/mid_0002.pgm"
expect_failure broken_sequence "right camera $WORK/mid_%04d.pgm stopped delivering frames: cannot decode $WORK/mid_0002.pgm" \
  --left "$WORK/ok_%04d.pgm" --right "$WORK/mid_%04d.pgm" --period 0.05

# A sequence that ends, played to shoal-vision on robot 1's camera bus (the default per-robot
# rule on both sides): three cycles, the end named, exit 0; the vision's estimates are recorded.
lcm-logger --lcm-url="$url" "$WORK/end.lcmlog" > /dev/null 2>&1 &
logger=$!
${SHOAL_EMULATOR:-} "$BIN/shoal-vision" --robot 1 --lcm-url "$url" > "$WORK/vision.out" 2>&1 &
vision=$!
sleep 2  # the vision and the logger subscribed, even on a loaded machine
rc=0
timeout 20 ${SHOAL_EMULATOR:-} "$BIN/shoal-camera" --robot 1 --lcm-url "$url" --left "$WORK/ok_%04d.pgm" \
  --right "$WORK/ok_%04d.pgm" --period 0.2 > "$WORK/end.out" 2> "$WORK/end.err" || rc=$?
[[ $rc -eq 0 ]] || fail "a sequence that ends: exit status $rc, want 0 ($(cat "$WORK/end.err"))"
grep -qF "right camera $WORK/ok_%04d.pgm: image sequence ended after 3 frames" "$WORK/end.err" \
  || fail "the end of the sequence is not named: $(cat "$WORK/end.err")"
grep -q "3 cycles published" "$WORK/end.out" || fail "not 3 cycles: $(cat "$WORK/end.out")"
sleep 1.5  # the vision reports the stop 0.6 s after the last image
kill -0 $vision 2> /dev/null || fail "shoal-vision exited: $(cat "$WORK/vision.out")"
kill -TERM $vision
for _ in $(seq 50); do kill -0 $vision 2> /dev/null || break; sleep 0.1; done
kill -0 $vision 2> /dev/null && fail "shoal-vision did not stop within 5 s of SIGTERM"
wait $vision || fail "shoal-vision failed: $(cat "$WORK/vision.out")"
kill -INT $logger
wait $logger 2> /dev/null || true
${SHOAL_EMULATOR:-} "$CHECK" estimates "$WORK/end.lcmlog" 1 > "$WORK/estimates.txt"
# Three cycles (dark frames: nothing seen), both images paired (tick -1), then the stop.
[[ $(wc -l < "$WORK/estimates.txt") -eq 4 ]] || fail "want 4 estimates: $(cat "$WORK/estimates.txt")"
awk '$2 != -1 || $3 != 0 { bad = 1 } END { exit bad }' "$WORK/estimates.txt" \
  || fail "estimates not of hardware frames, or seen: $(cat "$WORK/estimates.txt")"
grep -q "3 cycles" "$WORK/vision.out" || fail "shoal-vision did not pair 3 cycles: $(cat "$WORK/vision.out")"
grep -q "0 one-camera" "$WORK/vision.out" || fail "a half cycle: $(cat "$WORK/vision.out")"
echo "PASS"
