#!/usr/bin/env bash
# A vision of one's own in robot 1's place (shoal-run --vision 1=CMD, shoal.node.run_vision): it
# gets both images of every tick (rendered) or the LED rays (analytic), answers each tick, and
# the follower, seeing nothing, searches (left pectoral at lost.search_pectoral_hz, 5 Hz).
source "$(dirname "$0")/../e2e/lib.sh"
s=$SCEN/5_1_outside_tanh.yaml
for p in rendered analytic; do
  "$BIN/shoal-run" --scenario $s --perception $p --duration 10 --quiet --out "$WORK/$p" \
    --vision 1='python3 test/byo/blind_vision.py' > "$WORK/$p.out" 2>&1 || { cat "$WORK/$p.out"; fail "$p: shoal-run failed"; }
  cat "$WORK/$p.out"
  grep -q "0 late, 0 missing" "$WORK/$p.out" || fail "$p: commands late or missing"
  log=$(ls "$WORK/$p"/*.procs/vision_R1.log)
  cat "$log"
  # As many cycles as the robot had ticks (the sim counts the estimates it received).
  n=$(grep -o 'vision R1=[0-9]*' "$WORK/$p.out" | cut -d= -f2)
  [[ $n -ge 18 ]] || fail "$p: only $n vision cycles in 10 s"
  want=$([[ $p == rendered ]] && echo "$n image pairs, 0 ray sets" || echo "0 image pairs, $n ray sets")
  grep -q "blind_vision: $want" "$log" || fail "$p: the vision did not get every tick's inputs ($want)"
  "$BIN/shoal-log" csv "$WORK/$p"/*.lcmlog -o "$WORK/$p.csv" > /dev/null
  # fins.csv: utime, tick, robot, caudal, pectoral left, pectoral right, dorsal
  head -1 "$WORK/$p.csv/fins.csv"
  searching=$(awk -F, 'NR > 1 && $3 == 1 && $5 == 5' "$WORK/$p.csv/fins.csv" | wc -l)
  [[ $searching -ge 10 ]] || fail "$p: the blind follower did not search ($searching cycles at 5 Hz)"
done
echo PASS
