# Shared by the shoal-sweep tests (run from the source tree; SHOAL_BIN points at build/bin).
set -euo pipefail
BIN=${SHOAL_BIN:?SHOAL_BIN must point at build/bin}
SWEEP=$BIN/shoal-sweep
PY=/usr/bin/python3
WORK=$(mktemp -d /tmp/shoal-sweep-test.XXXXXX)
bg_pids=()
cleanup() {
  for p in "${bg_pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  rm -rf "$WORK"
}
trap cleanup EXIT
SRC=$(pwd)
fail() { echo "FAIL: $*" >&2; exit 1; }
# sweep_file NAME LOG MODE PERCEPTION SEEDS DURATION [SET_YAML]: writes $WORK/NAME.yaml
sweep_file() {
  local f=$WORK/$1.yaml
  cat >"$f" <<YAML
name: $1
scenarios: [$SRC/config/scenarios/5_1_inside_tanh.yaml]
seeds: {count: $5, first: 0}
duration_s: $6
mode: $3
perception: $4
log: $2
metrics_from_s: 2
${7:-}
YAML
  echo "$f"
}
# py EXPR ARGS...: evaluates a Python expression; sys.argv[1:] are the arguments.
py() { local e=$1; shift; "$PY" -c "import json, sys, os, glob, csv; print($e)" "$@"; }
# status_of DIR RUN_GLOB FIELD
status_of() { py "json.load(open(glob.glob(sys.argv[1] + '/runs/' + sys.argv[2] + '/status.json')[0])).get(sys.argv[3])" "$@"; }
