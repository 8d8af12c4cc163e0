#!/usr/bin/env bash
# Robot buses: each robot's inputs travel on a bus of its own (the default) or on the main bus
# (--robot-bus shared), and the camera frames in shared memory (shoal-run's default) or in image_t
# messages (--image-transport udp); every way the run is the same, bit for bit. Images never reach
# the main bus, a process listening where the sim does not send is named at the handshake
# instead of leaving the run to time out, and a vision that cannot open the frames' segment says
# so and exits.
source "$(dirname "$0")/lib.sh"
s=$SCEN/4_1_side_by_side.yaml
"$BIN/shoal-run" --scenario $s --duration 10 --quiet --out "$WORK" --log "$WORK/own.lcmlog"
"$BIN/shoal-run" --scenario $s --duration 10 --quiet --out "$WORK" --robot-bus shared \
  --log "$WORK/shared.lcmlog"
"$BIN/shoal-log" compare "$WORK/own.lcmlog" "$WORK/shared.lcmlog" ||
  fail "the run on a shared bus differs from the run on robot buses"
"$BIN/shoal-run" --scenario $s --duration 10 --quiet --out "$WORK" --image-transport udp \
  --log "$WORK/udp.lcmlog"
"$BIN/shoal-log" compare "$WORK/own.lcmlog" "$WORK/udp.lcmlog" ||
  fail "the run with frames in image_t messages differs from the one with frames in shared memory"
# A /dev/shm too small for the frames (its own tmpfs, in a mount namespace of its own): the sim
# says so and the run goes on with image_t messages, the same run.
if unshare -m true 2>/dev/null; then
  unshare -m sh -c 'mount -t tmpfs -o size=64k tmpfs /dev/shm && exec "$@"' sh \
    "$BIN/shoal-run" --scenario $s --duration 10 --quiet --out "$WORK" \
    --log "$WORK/small_shm.lcmlog" > "$WORK/small_shm.out" 2>&1 ||
    { cat "$WORK/small_shm.out"; fail "the run failed with a /dev/shm too small for its frames"; }
  grep -F "get their frames in image_t messages" "$WORK/small_shm.out" ||
    { cat "$WORK/small_shm.out"; fail "the sim did not say that the frames went in image_t messages"; }
  "$BIN/shoal-log" compare "$WORK/own.lcmlog" "$WORK/small_shm.lcmlog" ||
    fail "the run with a full /dev/shm differs"
else
  echo "SKIP: no mount namespace here (needs root): the full /dev/shm case is not run"
fi

# Every sim removes its segments (those of sims still running, in parallel tests, stay).
for seg in /dev/shm/shoal-*; do
  [[ -e $seg ]] || continue
  pid=${seg#/dev/shm/shoal-}; pid=${pid%%-*}
  kill -0 "$pid" 2>/dev/null || fail "a shared-memory segment left behind: $seg"
done

# What travels where: loggers on the main bus, robot 1's bus and robot 1's camera bus.
url='udpm://239.255.76.67:7668?ttl=0&recv_buf_size=8388608'
r1='udpm://239.255.76.67:7769?ttl=0&recv_buf_size=8388608'
c1='udpm://239.255.76.67:7869?ttl=0&recv_buf_size=8388608'
for transport in shm udp; do
loggers=()
for bus in main:$url r1:$r1 c1:$c1; do
  lcm-logger --lcm-url="${bus#*:}" "$WORK/$transport-${bus%%:*}_bus.lcmlog" > /dev/null 2>&1 &
  loggers+=($!)
done
sleep 0.5
"$BIN/shoal-run" --scenario $s --duration 3 --quiet --out "$WORK" --lcm-url "$url" \
  --image-transport $transport --log "$WORK/run.lcmlog" > /dev/null
sleep 0.3
kill -INT "${loggers[@]}"; wait "${loggers[@]}" 2>/dev/null || true
echo "--image-transport $transport:"
python3 - "$WORK/$transport-"{main,r1,c1}_bus.lcmlog $transport <<'PY' || fail "messages on the wrong bus ($transport)"
import struct, sys
def channels(path):
    seen, data, i = {}, open(path, "rb").read(), 0
    while i + 28 <= len(data):
        sync, num, ts, clen, dlen = struct.unpack(">IqqII", data[i:i + 28])
        assert sync == 0xEDA1DA01
        ch = data[i + 28:i + 28 + clen].decode()
        seen[ch] = seen.get(ch, 0) + 1
        i += 28 + clen + dlen
    return seen
main, r1, c1 = (channels(p) for p in sys.argv[1:4])
# In shared memory, the frames' reference replaces the two images and the tick copy that closed
# their cycle (the final tick still comes).
cams = {"SHOAL_R1_CAMS_SHM"} if sys.argv[4] == "shm" else {"SHOAL_R1_CAM_LEFT", "SHOAL_R1_CAM_RIGHT"}
print("main bus:", sorted(main.items()))
print("robot 1's bus:", sorted(r1.items()))
print("robot 1's camera bus:", sorted(c1.items()))
assert not any(c.endswith(("_CAM_LEFT", "_CAM_RIGHT", "_LED_RAYS", "_CAMS_SHM")) for c in main), "images on the main bus"
for c in ("SHOAL_TRUTH", "SHOAL_R0_DEPTH", "SHOAL_R1_DEPTH", "SHOAL_R1_LEADER", "SHOAL_R0_FINS", "SHOAL_R1_FINS"):
    assert main.get(c, 0) > 0, c + " missing on the main bus"
for bus, name, want in ((r1, "robot 1's bus", {"SHOAL_R1_DEPTH", "SHOAL_R1_LEADER", "SHOAL_TICK"}),
                        (c1, "robot 1's camera bus", cams | {"SHOAL_TICK"})):
    for c in want:
        assert bus.get(c, 0) > 0, c + " missing on " + name
    extra = set(bus) - want - {"SHOAL_HELLO", "LCM_SELF_TEST"}
    assert not extra, name + " carries " + str(sorted(extra))
if sys.argv[4] == "shm":
    assert c1["SHOAL_TICK"] <= 2, "tick copies on the camera bus: %d" % c1["SHOAL_TICK"]
PY
done

# A vision told of frames in a segment it cannot open: it names the segment and what to do, and
# exits non-zero (a vision that cannot see would otherwise leave its robot blind).
"$BIN/shoal-vision" --robot 1 --config $s --lcm-url "$url" > "$WORK/v_shm.out" 2>&1 &
vision=$!
py=${SHOAL_VENV_PYTHON:-$BIN/../venv/bin/python3}
"$py" - "$c1" $vision <<'PY' || fail "could not send the reference"
import os, sys, time
import lcm
from shoal import shm_images_t
m = shm_images_t()
m.utime, m.tick, m.robot_id, m.width, m.height, m.pixel_format = 0, 0, 1, 256, 192, 1
m.segment, m.slot, m.sequence = "/shoal-0-0-R1", 0, 2
bus = lcm.LCM(sys.argv[1])
for _ in range(100):  # until the vision, once subscribed, reads it and exits
    bus.publish("SHOAL_R1_CAMS_SHM", m.encode())
    time.sleep(0.05)
    try:
        os.kill(int(sys.argv[2]), 0)
    except ProcessLookupError:
        break
PY
if wait $vision; then fail "the vision went on without its frames"; fi
cat "$WORK/v_shm.out"
grep -qF "cannot open the shared-memory segment /shoal-0-0-R1" "$WORK/v_shm.out" ||
  fail "the vision did not name the segment"
grep -qF -- "--image-transport udp" "$WORK/v_shm.out" || fail "the vision did not say what to do"

# A vision on the shared bus, a sim sending per robot: the handshake names the mismatch.
"$BIN/shoal-vision" --robot 1 --config $s --lcm-url "$url" --robot-bus shared > "$WORK/v.out" 2>&1 &
for id in 0 1; do "$BIN/shoal-controller" --robot $id --scenario $s --lcm-url "$url" > "$WORK/c$id.out" 2>&1 & done
if "$BIN/shoal-sim" --scenario $s --lockstep --duration 2 --lcm-url "$url" --handshake-timeout 10 \
  > "$WORK/sim.out" 2> "$WORK/sim.err"; then
  fail "the sim ran with a vision listening on the wrong bus"
fi
cat "$WORK/sim.err"
grep -qF "shoal-vision --robot 1 listens on $url, but this sim sends its inputs on $c1" \
  "$WORK/sim.err" || fail "the mismatch was not named"
echo "PASS"
