#!/usr/bin/env bash
# Proves the robot-side executables link neither Bullet nor OSMesa (nor GL).
set -euo pipefail
dir=${1:-build-robot}
status=0
for exe in shoal-vision shoal-controller; do
  bin="$dir/bin/$exe"
  if [[ ! -x "$bin" ]]; then echo "check-robot-deps: $bin was not built" >&2; status=1; continue; fi
  if ldd "$bin" | grep -E '(libBullet|libLinearMath|libOSMesa|libGL\.|libGLX|libEGL|libgallium)'; then
    echo "check-robot-deps: $exe links a simulator-only library" >&2
    status=1
  else
    echo "check-robot-deps: $exe links no Bullet, OSMesa or GL"
  fi
done
exit $status
