#!/usr/bin/env bash
# Robot buses: each robot's inputs travel on a bus of its own (the default) or on the main bus
# (--robot-bus shared); either way the run is the same, bit for bit. Images never reach the
# main bus, and a process listening where the sim does not send is named at the handshake
# instead of leaving the run to time out.
source "$(dirname "$0")/lib.sh"
s=$SCEN/4_1_side_by_side.yaml
"$BIN/shoal-run" --scenario $s --duration 10 --quiet --out "$WORK" --log "$WORK/own.lcmlog"
"$BIN/shoal-run" --scenario $s --duration 10 --quiet --out "$WORK" --robot-bus shared \
  --log "$WORK/shared.lcmlog"
"$BIN/shoal-log" compare "$WORK/own.lcmlog" "$WORK/shared.lcmlog" ||
  fail "the run on a shared bus differs from the run on robot buses"

# What travels where: loggers on the main bus, robot 1's bus and robot 1's camera bus.
url='udpm://239.255.76.67:7668?ttl=0&recv_buf_size=8388608'
r1='udpm://239.255.76.67:7769?ttl=0&recv_buf_size=8388608'
c1='udpm://239.255.76.67:7869?ttl=0&recv_buf_size=8388608'
loggers=()
for bus in main:$url r1:$r1 c1:$c1; do
  lcm-logger --lcm-url="${bus#*:}" "$WORK/${bus%%:*}_bus.lcmlog" > /dev/null 2>&1 &
  loggers+=($!)
done
sleep 0.5
"$BIN/shoal-run" --scenario $s --duration 3 --quiet --out "$WORK" --lcm-url "$url" \
  --log "$WORK/run.lcmlog" > /dev/null
sleep 0.3
kill -INT "${loggers[@]}"; wait "${loggers[@]}" 2>/dev/null || true
python3 - "$WORK/main_bus.lcmlog" "$WORK/r1_bus.lcmlog" "$WORK/c1_bus.lcmlog" <<'PY' || fail "messages on the wrong bus"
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
print("main bus:", sorted(main.items()))
print("robot 1's bus:", sorted(r1.items()))
print("robot 1's camera bus:", sorted(c1.items()))
assert not any(c.endswith(("_CAM_LEFT", "_CAM_RIGHT", "_LED_RAYS")) for c in main), "images on the main bus"
for c in ("SHOAL_TRUTH", "SHOAL_R0_DEPTH", "SHOAL_R1_DEPTH", "SHOAL_R1_LEADER", "SHOAL_R0_FINS", "SHOAL_R1_FINS"):
    assert main.get(c, 0) > 0, c + " missing on the main bus"
for bus, name, want in ((r1, "robot 1's bus", {"SHOAL_R1_DEPTH", "SHOAL_R1_LEADER", "SHOAL_TICK"}),
                        (c1, "robot 1's camera bus", {"SHOAL_R1_CAM_LEFT", "SHOAL_R1_CAM_RIGHT", "SHOAL_TICK"})):
    for c in want:
        assert bus.get(c, 0) > 0, c + " missing on " + name
    extra = set(bus) - want - {"SHOAL_HELLO", "LCM_SELF_TEST"}
    assert not extra, name + " carries " + str(sorted(extra))
PY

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
