#!/usr/bin/env bash
# The robot side of another architecture in the loop: the host's shoal-sim in lockstep with
# shoal-vision and shoal-controller from a cross build, run under qemu-user by shoal-run
# (--robot-bin), against the host's in-process run of the same scenario and seed.
#   same-bits: the ground truth is bit-identical (and every fin command and leader estimate);
#   figures:   the first tick at which a fin command differs is reported, and the formation
#              figures (shoal-log metrics: converged, mean and sd of the distance to the leader
#              per follower) are within 5 mm of the host's.
# Usage: cross_loop.sh HOST_BIN ROBOT_BIN same-bits|figures SCENARIO DURATION_S
set -euo pipefail
host=$1 robot=$2 mode=$3 scenario=$4 duration=$5
SHOAL_BIN=$host source "$(dirname "$0")/../e2e/lib.sh"
for exe in shoal-sim shoal-run shoal-log; do
  [[ -x "$host/$exe" ]] || fail "no $host/$exe: the host build comes first (make build)"
done
name=$(basename "$scenario" .yaml)
"$host/shoal-sim" --scenario "$scenario" --in-process --duration "$duration" --quiet \
  --log "$WORK/host.lcmlog"
"$host/shoal-run" --scenario "$scenario" --duration "$duration" --quiet --out "$WORK" \
  --robot-bin "$robot" --log "$WORK/robot.lcmlog" | grep 'robot programs from' ||
  fail "shoal-run did not run the robot programs of $robot"

# compare A B REGEX: passes when the channels are identical and at least one message was compared.
compare() {
  local out
  out=$("$host/shoal-log" compare "$WORK/host.lcmlog" "$WORK/robot.lcmlog" --channels "$1") || {
    echo "$out"; return 1; }
  echo "$name $1: $out"
  [[ $out =~ \(([0-9]+)\ messages ]] && (( BASH_REMATCH[1] > 0 )) || fail "$1: nothing compared"
}

case "$mode" in
  same-bits)
    compare SHOAL_TRUTH || fail "$name: the truth differs between the host and $robot"
    compare 'SHOAL_R[0-9]+_(FINS|LEADER)' || fail "$name: fin commands or estimates differ"
    ;;
  figures)
    for log in host robot; do
      "$host/shoal-log" csv "$WORK/$log.lcmlog" -o "$WORK/$log.csv" > /dev/null
      "$host/shoal-log" metrics "$WORK/$log.lcmlog" --json > "$WORK/$log.json"
    done
    python3 - "$WORK" "$name" <<'PY'
import csv, json, sys
work, name = sys.argv[1], sys.argv[2]
def fins(log):
    with open(f"{work}/{log}.csv/fins.csv") as f:
        return [r for r in csv.reader(f)][1:]
a, b = fins("host"), fins("robot")
first = next((i for i, (x, y) in enumerate(zip(a, b)) if x[1:] != y[1:]), None)
if first is None and len(a) == len(b):
    print(f"{name}: every one of {len(a)} fin commands is identical")
else:
    i = first if first is not None else min(len(a), len(b))
    row = (a + b)[i] if first is None else a[i]
    print(f"{name}: the first fin command that differs is robot {row[2]}'s at tick {row[1]} "
          f"(command {i} of {len(a)})")
ha, hb = (json.load(open(f"{work}/{log}.json")) for log in ("host", "robot"))
bad = []
for fa, fb in zip(ha["followers"], hb["followers"]):
    da = fa["dist_leader_mean_m"] - fb["dist_leader_mean_m"]
    ds = fa["dist_leader_std_m"] - fb["dist_leader_std_m"]
    print(f"{name}: follower R{fa['id']}: mean {fa['dist_leader_mean_m']:.4f} vs "
          f"{fb['dist_leader_mean_m']:.4f} m, sd {fa['dist_leader_std_m']:.4f} vs "
          f"{fb['dist_leader_std_m']:.4f} m, converged {fa['converged']} vs {fb['converged']}")
    if abs(da) > 0.005 or abs(ds) > 0.005 or fa["converged"] != fb["converged"]:
        bad.append(fa["id"])
if len(ha["followers"]) != len(hb["followers"]) or not ha["followers"]:
    sys.exit(f"FAIL: {name}: followers {len(ha['followers'])} vs {len(hb['followers'])}")
if bad:
    sys.exit(f"FAIL: {name}: followers {bad} differ by more than 5 mm (or in converged)")
PY
    ;;
  *) fail "unknown mode $mode" ;;
esac
echo PASS
