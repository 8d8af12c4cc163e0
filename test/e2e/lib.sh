# Shared by the end-to-end tests. They run inside shoal-netns (a private network
# namespace), so the simulator bus cannot reach or hear anything outside the test.
set -euo pipefail
BIN=${SHOAL_BIN:?SHOAL_BIN must point at build/bin}
WORK=$(mktemp -d /tmp/shoal-e2e.XXXXXX)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$WORK"' EXIT
SCEN=config/scenarios
fail() { echo "FAIL: $*" >&2; exit 1; }
# json FILE EXPR: evaluates a Python expression over the parsed JSON document `m`.
json() { python3 -c "import json,sys; m=json.load(open(sys.argv[1])); print($2)" "$1"; }
# report_drain FILE: "S END" from a sim's run report (shoal-sim --report): how long the drain of
# the bus into the log took after the final tick, and how it ended (robots-gone or full-time).
report_drain() { json "$1" '"%s %s" % (m["drain"]["s"], m["drain"]["end"])'; }
