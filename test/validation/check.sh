#!/bin/bash
# A reduced scripts/validate.py run for ctest, into a temporary directory (never docs/): two
# trials of the two tanh conditions, 300 s, with --check's loose bounds.
# Usage: check.sh PYTHON3 BIN_DIR
set -euo pipefail
python3=$1
bin=$2
root=$(cd "$(dirname "$0")/../.." && pwd)
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$python3" "$root/scripts/validate.py" --bin "$bin" --trials 2 \
  --experiments 5_1_outside_tanh,5_1_inside_tanh --duration 300 --check --out "$out"
test -s "$out/VALIDATION.md"
