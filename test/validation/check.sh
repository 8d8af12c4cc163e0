#!/bin/bash
# A reduced scripts/validate.py run for ctest, into a temporary directory (never docs/): two
# trials of the two tanh conditions, 300 s, with --check's bounds (scripts/validate.py).
# Usage: check.sh PYTHON3 BIN_DIR
set -euo pipefail
python3=$1
bin=$2
root=$(cd "$(dirname "$0")/../.." && pwd)
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
experiments=(5_1_outside_tanh 5_1_inside_tanh)
"$python3" "$root/scripts/validate.py" --bin "$bin" --trials 2 \
  --experiments "$(IFS=,; echo "${experiments[*]}")" --duration 300 --check --out "$out" |
  tee "$out/check.txt"
test -s "$out/VALIDATION.md"
# Each experiment was compared with the reference (a check that compared nothing would hold).
for e in "${experiments[@]}"; do
  grep -q "^check held: $e (b) vs (a): mean of trial means" "$out/check.txt" || {
    echo "FAIL: $e: shoal's column (b) was not compared with the reference data" >&2; exit 1; }
done
