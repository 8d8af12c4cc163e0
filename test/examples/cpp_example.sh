#!/usr/bin/env bash
# examples/cpp/ against an installed shoal: install this build into a temporary prefix, build the
# example with find_package(shoal), and let it drive the follower of a lockstep run in place of
# shoal-controller. It must answer every tick and bring the follower to its leader, on robot
# buses (SHOAL_ROBOT_BUS_URL given) and on the shared bus (derived from SHOAL_ROBOT_BUS) alike.
# Usage: cpp_example.sh BUILD_DIR CMAKE GENERATOR CXX_COMPILER
source "$(dirname "$0")/../e2e/lib.sh"
build=$1 cmake=$2 generator=$3 cxx=$4
"$cmake" --install "$build" --prefix "$WORK/prefix" > "$WORK/install.out" ||
  fail "cmake --install failed: $(tail -n 5 "$WORK/install.out")"
"$cmake" -S examples/cpp -B "$WORK/b" -G "$generator" -DCMAKE_CXX_COMPILER="$cxx" \
  -DCMAKE_PREFIX_PATH="$WORK/prefix" > "$WORK/configure.out" 2>&1 ||
  { cat "$WORK/configure.out"; fail "examples/cpp does not configure against the package"; }
"$cmake" --build "$WORK/b" > "$WORK/build.out" 2>&1 ||
  { cat "$WORK/build.out"; fail "examples/cpp does not build against the package"; }
mine=$WORK/b/my_controller

# Without its settings it says which one is missing.
if env -u SHOAL_ROBOT_ID "$mine" > /dev/null 2> "$WORK/noenv.err"; then
  fail "my_controller ran without SHOAL_ROBOT_ID"
fi
grep -q 'SHOAL_ROBOT_ID is not set' "$WORK/noenv.err" ||
  fail "no clear message: $(cat "$WORK/noenv.err")"

s=$SCEN/5_1_outside_tanh.yaml
url='udpm://239.255.76.67:7668?ttl=0&recv_buf_size=8388608'
r1='udpm://239.255.76.67:7769?ttl=0&recv_buf_size=8388608'  # robot 1's bus: port + 100 + 1
# run NAME per-robot|shared: the sim, robot 1's vision, robot 0's shoal-controller and
# my_controller for robot 1, started by hand as shoal-run would.
run() {
  local name=$1 bus=$2 out=$WORK/$1
  mkdir -p "$out"
  "$BIN/shoal-vision" --robot 1 --config $s --lcm-url "$url" --robot-bus $bus > "$out/v1.out" 2>&1 &
  local others=($!)
  "$BIN/shoal-controller" --robot 0 --scenario $s --lcm-url "$url" --robot-bus $bus \
    > "$out/c0.out" 2>&1 &
  others+=($!)
  if [[ $bus == per-robot ]]; then
    SHOAL_ROBOT_ID=1 SHOAL_LCM_URL=$url SHOAL_ROBOT_BUS_URL=$r1 SHOAL_SCENARIO=$s \
      "$mine" > "$out/c1.out" 2>&1 &
  else
    SHOAL_ROBOT_ID=1 SHOAL_LCM_URL=$url SHOAL_ROBOT_BUS=shared SHOAL_SCENARIO=$s \
      "$mine" > "$out/c1.out" 2>&1 &
  fi
  local me=$!
  "$BIN/shoal-sim" --scenario $s --seed 1 --lockstep --duration 30 --response-timeout 2 \
    --perception analytic --lcm-url "$url" --robot-bus $bus --log "$out/run.lcmlog" \
    > "$out/sim.out" 2> "$out/sim.err" || { cat "$out/sim.err"; fail "$name: shoal-sim failed"; }
  wait $me || fail "$name: my_controller exited with $?: $(cat "$out/c1.out")"
  wait "${others[@]}" || fail "$name: robot 1's vision or robot 0's controller failed"
  cat "$out/sim.out" "$out/c1.out"
  ! grep -q 'did not answer' "$out/sim.out" "$out/sim.err" || fail "$name: a process did not answer"
  grep -q 'fin commands: 0 late, 0 missing' "$out/sim.out" ||
    fail "$name: fin commands late or missing"
  # Robot 1 answered every tick it was given: as many commands as its vision had cycles.
  local fins vision
  fins=$(grep -o 'controller R1=[0-9]*' "$out/sim.out" | cut -d= -f2)
  vision=$(grep -o 'vision R1=[0-9]*' "$out/sim.out" | cut -d= -f2)
  [[ -n $fins && $fins -gt 0 && $fins == "$vision" ]] ||
    fail "$name: robot 1 sent ${fins:-no} fin commands for ${vision:-no} ticks"
  grep -q "my_controller: robot 1 (follower): $fins cycles" "$out/c1.out" ||
    fail "$name: my_controller did not step once per command sent"
}
run own per-robot
run shared shared
"$BIN/shoal-log" compare "$WORK/own/run.lcmlog" "$WORK/shared/run.lcmlog" ||
  fail "the run on the shared bus differs from the run on robot buses"

# The follower went for its leader: from about 2.9 m apart (seed 1) to within 1.5 m.
"$BIN/shoal-log" csv "$WORK/own/run.lcmlog" -o "$WORK/csv" > /dev/null
python3 - "$WORK/csv/truth.csv" <<'PY' || fail "the follower did not close on its leader"
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
def at(tick_rows, i):
    return next((float(r["x_m"]), float(r["y_m"])) for r in tick_rows if r["id"] == str(i))
first = [r for r in rows if r["utime"] == rows[0]["utime"]]
last = [r for r in rows if r["utime"] == rows[-1]["utime"]]
d0 = math.dist(at(first, 0), at(first, 1))
d1 = math.dist(at(last, 0), at(last, 1))
moved = math.dist(at(first, 1), at(last, 1))
print(f"follower to leader: {d0:.2f} m at the start, {d1:.2f} m at the end; moved {moved:.2f} m")
assert d0 > 2.5 and d1 < 1.5 and moved > 1.0
PY
echo "PASS"
