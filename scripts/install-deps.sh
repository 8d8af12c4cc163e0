#!/usr/bin/env bash
# Installs the Debian 12 packages shoal needs, by name. A no-op when all are present.
# Usage: scripts/install-deps.sh [--robot-only | --cross arm64|armel]
#   --cross ARCH: what a robot-side cross build needs on the host besides the robot-only set:
#   Debian's cross compiler, mmdebstrap for the target's sysroot, qemu-user to run its tests.
set -euo pipefail

common=(
  g++ make cmake ninja-build pkg-config git
  libeigen3-dev libyaml-cpp-dev
  liblcm-dev liblcm-bin libglib2.0-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  # OpenCV: only the modules the vision and its tests use (libopencv-dev would pull
  # in VTK, Qt, GDAL and MPI, over 200 packages); cmake/FindShoalOpenCV.cmake finds them.
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev
  # shoal-camera on the robot: its cameras (V4L2) and recorded video through OpenCV's videoio
  libopencv-videoio-dev
  # make deb: dpkg-shlibdeps names the Debian packages the robot programs need
  dpkg-dev
  # multi-process tests: private network namespaces (unshare, ip)
  iproute2 util-linux
  # shoal-log plot, shoal-sweep
  python3 python3-numpy python3-matplotlib python3-yaml
  # build/venv (scripts/install-venv.sh): LCM's Python wheel for shoal.node and the examples
  python3-venv
  # the Python package's tests (ctest label python)
  python3-pytest
)
sim=(libbullet-dev libosmesa6-dev libgl-dev libpng-dev
  # shoal.sim, the engine as a Python extension (src/python/ext)
  python3-dev pybind11-dev
  # shoal-fit's least squares (scipy.optimize.least_squares)
  python3-scipy
  # shoal-sweep's Slurm backend and its test (a single-node Slurm started by test/sweep/slurm.sh)
  slurm-wlm munge
  # shoal-view's browser test (test/view/browser_test.py: headless Chromium over DevTools)
  chromium python3-websocket
  # make bench: the robot side's instruction counts (callgrind) and peak memory (GNU time)
  valgrind time)

pkgs=("${common[@]}")
case "${1:-}" in
  --robot-only) ;;
  --cross)
    case "${2:-}" in
      arm64|armel) pkgs+=(mmdebstrap "crossbuild-essential-$2" qemu-user-static) ;;
      *) echo "install-deps: --cross takes arm64 or armel, not '${2:-}'" >&2; exit 2 ;;
    esac ;;
  "") pkgs+=("${sim[@]}") ;;
  *) echo "install-deps: unknown option '$1'" >&2; exit 2 ;;
esac

missing=()
for p in "${pkgs[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [[ ${#missing[@]} -eq 0 ]]; then exit 0; fi

echo "install-deps: installing ${missing[*]}"
sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
