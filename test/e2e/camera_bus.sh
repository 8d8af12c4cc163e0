#!/usr/bin/env bash
# Camera transport: the images travel on a bus per robot (the default) or on the main bus
# (--camera-bus shared); either way the run is the same, bit for bit. A vision listening where
# the sim does not send is named at the handshake instead of leaving the run to time out.
source "$(dirname "$0")/lib.sh"
s=$SCEN/4_1_side_by_side.yaml
"$BIN/shoal-run" --scenario $s --duration 10 --quiet --out "$WORK" --log "$WORK/own.lcmlog"
"$BIN/shoal-run" --scenario $s --duration 10 --quiet --out "$WORK" --camera-bus shared \
  --log "$WORK/shared.lcmlog"
"$BIN/shoal-log" compare "$WORK/own.lcmlog" "$WORK/shared.lcmlog" ||
  fail "the run on a shared camera bus differs from the run on per-robot camera buses"

# Only robot 1's vision hears robot 1's images: a listener on robot 1's camera bus records
# images, one on the main bus none.
url='udpm://239.255.76.67:7668?ttl=0&recv_buf_size=8388608'
cam1='udpm://239.255.76.67:7769?ttl=0&recv_buf_size=8388608'
lcm-logger --lcm-url="$url" "$WORK/main_bus.lcmlog" > /dev/null 2>&1 &
main_logger=$!
lcm-logger --lcm-url="$cam1" "$WORK/cam1_bus.lcmlog" > /dev/null 2>&1 &
cam_logger=$!
sleep 0.5
"$BIN/shoal-run" --scenario $s --duration 3 --quiet --out "$WORK" --lcm-url "$url" \
  --log "$WORK/run.lcmlog" > /dev/null
sleep 0.3
kill -INT $main_logger $cam_logger; wait $main_logger $cam_logger 2>/dev/null || true
python3 - "$WORK/main_bus.lcmlog" "$WORK/cam1_bus.lcmlog" <<'PY' || fail "camera channels on the wrong bus"
import struct, sys
def channels(path):
    seen = {}
    data = open(path, "rb").read()
    i = 0
    while i + 28 <= len(data):
        sync, num, ts, clen, dlen = struct.unpack(">IqqII", data[i:i + 28])
        assert sync == 0xEDA1DA01
        ch = data[i + 28:i + 28 + clen].decode()
        seen[ch] = seen.get(ch, 0) + 1
        i += 28 + clen + dlen
    return seen
main, cam = channels(sys.argv[1]), channels(sys.argv[2])
print("main bus:", sorted(main.items()))
print("robot 1's camera bus:", sorted(cam.items()))
assert not any(c.endswith(("_CAM_LEFT", "_CAM_RIGHT", "_LED_RAYS")) for c in main), "images on the main bus"
assert cam.get("SHOAL_R1_CAM_LEFT", 0) > 0 and cam.get("SHOAL_R1_CAM_RIGHT", 0) > 0
assert set(cam) <= {"SHOAL_R1_CAM_LEFT", "SHOAL_R1_CAM_RIGHT", "SHOAL_TICK", "LCM_SELF_TEST"}, sorted(cam)
assert main.get("SHOAL_R1_LEADER", 0) > 0 and main.get("SHOAL_TRUTH", 0) > 0
PY

# A vision on the shared bus, a sim sending per robot: the handshake names the mismatch.
"$BIN/shoal-vision" --robot 1 --config $s --lcm-url "$url" --camera-bus shared > "$WORK/v.out" 2>&1 &
for id in 0 1; do "$BIN/shoal-controller" --robot $id --scenario $s --lcm-url "$url" > "$WORK/c$id.out" 2>&1 & done
if "$BIN/shoal-sim" --scenario $s --lockstep --duration 2 --lcm-url "$url" --handshake-timeout 10 \
  > "$WORK/sim.out" 2> "$WORK/sim.err"; then
  fail "the sim ran with a vision listening on the wrong camera bus"
fi
cat "$WORK/sim.err"
grep -q "shoal-vision --robot 1 takes its camera channels from $url, but this sim sends them on $cam1" \
  "$WORK/sim.err" || fail "the mismatch was not named"
echo "PASS"
