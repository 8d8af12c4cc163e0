#!/usr/bin/env bash
# shoal-robot, the program the systemd unit shoal-robot@ID.service runs: what it starts for a
# leader and for a follower, with cameras or without; a file of another robot, a malformed
# file or an unknown key named with file, line and key; SIGTERM stops it all with status 0; a
# process that exits stops the others, named, with status 1. Usage: robot_test.sh BIN_DIR
set -euo pipefail
bin=$1
work=$(mktemp -d /tmp/shoal-robot-test.XXXXXX)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
scen=$PWD/config/scenarios/4_1_side_by_side.yaml
url='udpm://239.255.76.67:7731?ttl=0'

# Bad files: named with line and key, status non-zero, nothing started.
printf 'robot: 1\nscenario: %s\nscenari: x\n' "$scen" > "$work/typo.yaml"
if "$bin/shoal-robot" --config "$work/typo.yaml" > "$work/out" 2>&1; then fail "a typo was taken"; fi
grep -q "typo.yaml:3.*scenari" "$work/out" || fail "the typo is not named by line and key: $(cat "$work/out")"
printf 'robot: 1\nscenario: [\n' > "$work/broken.yaml"
if "$bin/shoal-robot" --config "$work/broken.yaml" > "$work/out" 2>&1; then fail "broken YAML was taken"; fi
grep -q "broken.yaml:" "$work/out" || fail "broken YAML is not named: $(cat "$work/out")"
printf 'robot: 7\nscenario: %s\n' "$scen" > "$work/absent.yaml"
if "$bin/shoal-robot" --config "$work/absent.yaml" > "$work/out" 2>&1; then fail "robot 7 was taken"; fi
grep -q "robot 7 is not in" "$work/out" || fail "the absent robot is not named: $(cat "$work/out")"
if "$bin/shoal-robot" --config config/robot/robot-1.yaml --robot 2 > "$work/out" 2>&1; then
  fail "robot 2 took robot 1's file"; fi
grep -q "is robot 1's" "$work/out" || fail "another robot's file is not named: $(cat "$work/out")"
# The example as shipped reads (its scenario path is the installed one: point it here).
sed "s|/usr/share/shoal/config/scenarios/4_1_side_by_side.yaml|$scen|" config/robot/robot-1.yaml \
  > "$work/example.yaml"

# A leader: its controller alone; SIGTERM stops it with status 0.
printf 'robot: 0\nscenario: %s\nlcm_url: "%s"\n' "$scen" "$url" > "$work/leader.yaml"
"$bin/shoal-robot" --config "$work/leader.yaml" --robot 0 > "$work/leader.out" 2>&1 &
pid=$!
for _ in $(seq 50); do grep -q "starting shoal-controller R0" "$work/leader.out" && break; sleep 0.1; done
sleep 1
kill -0 $pid 2>/dev/null || fail "the leader's shoal-robot exited: $(cat "$work/leader.out")"
[[ $(grep -c "^shoal-robot: starting" "$work/leader.out") -eq 1 ]] ||
  fail "a leader starts its controller alone: $(cat "$work/leader.out")"
kill -TERM $pid
rc=0; wait $pid || rc=$?
[[ $rc -eq 0 ]] || fail "SIGTERM: status $rc, want 0: $(cat "$work/leader.out")"

# A follower without cameras: vision and controller, the images from the bus.
printf 'robot: 1\nscenario: %s\nlcm_url: "%s"\n' "$scen" "$url" > "$work/hil.yaml"
"$bin/shoal-robot" --config "$work/hil.yaml" > "$work/hil.out" 2>&1 &
pid=$!
sleep 1.5
kill -TERM $pid; wait $pid || fail "the follower without cameras failed: $(cat "$work/hil.out")"
grep -q "names no cameras" "$work/hil.out" || fail "no word of the images' source: $(cat "$work/hil.out")"
grep -q "starting shoal-vision R1" "$work/hil.out" && grep -q "starting shoal-controller R1" "$work/hil.out" ||
  fail "the follower's vision and controller did not start: $(cat "$work/hil.out")"
grep -q "starting shoal-camera" "$work/hil.out" && fail "a camera started without cameras"

# A follower whose camera is missing: shoal-camera exits, the others are stopped, status 1.
sed -e "s|/dev/video0|$work/no-such-camera.mp4|" -e 's|^  switch:.*||' -e "s|^lcm_url:.*|lcm_url: \"$url\"|" \
  "$work/example.yaml" > "$work/follower.yaml"
rc=0
timeout 30 "$bin/shoal-robot" --config "$work/follower.yaml" --robot 1 > "$work/follower.out" 2>&1 || rc=$?
[[ $rc -eq 1 ]] || fail "a camera that cannot open: status $rc, want 1: $(cat "$work/follower.out")"
grep -q "no-such-camera.mp4" "$work/follower.out" || fail "the missing camera is not named: $(cat "$work/follower.out")"
grep -q "shoal-camera R1 exited with status 1; stopping robot 1's other processes" "$work/follower.out" ||
  fail "the camera's exit is not named: $(cat "$work/follower.out")"
echo "robot_test: ok"
