#!/usr/bin/env bash
# Proves the robot-side executables are built for the robot's architecture and link neither
# Bullet nor OSMesa (nor GL), directly or through any library they load.
# Usage: scripts/check-robot-deps.sh [DIR [ARCH]]
#   DIR: a robot-side build (default build-robot); ARCH: amd64, arm64 or armel (default: from a
#   DIR named build-robot-ARCH, else this machine's). Cross builds are read with readelf against
#   DIR/sysroot, native ones with ldd.
set -euo pipefail
dir=${1:-build-robot}
arch=${2:-}
if [[ -z "$arch" ]]; then
  case "$(basename "$dir")" in
    build-robot-arm64) arch=arm64 ;;
    build-robot-armel) arch=armel ;;
    *) arch=$(dpkg --print-architecture) ;;
  esac
fi
case "$arch" in
  amd64) machine='Advanced Micro Devices X86-64'; triple=x86_64-linux-gnu ;;
  arm64) machine=AArch64; triple=aarch64-linux-gnu ;;
  armel) machine=ARM; triple=arm-linux-gnueabi ;;
  *) echo "check-robot-deps: unknown architecture '$arch'" >&2; exit 2 ;;
esac
forbidden='^(libBullet|libLinearMath|libOSMesa|libGL\.|libGLX|libEGL|libgallium|libglapi)'
# shoal-camera links OpenCV's core, which Debian builds with OpenGL interop: it loads GLVND's
# dispatch (libGLX, libGLdispatch), never a GL implementation, and neither Bullet nor OSMesa.
forbidden_camera='^(libBullet|libLinearMath|libOSMesa|libGL\.|libGLX_|libEGL_|libgallium|libglapi)'
host_arch=$(dpkg --print-architecture)
sysroot="$dir/sysroot"

# Every shared library an ELF file loads, transitively, by soname: from the sysroot's library
# directories for a cross build (the loader's own search order is not needed to name them).
needed() { readelf -d "$1" 2>/dev/null | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p'; }
closure() {
  local -A seen=()
  local queue=("$1") f lib path
  while [[ ${#queue[@]} -gt 0 ]]; do
    f=${queue[0]}; queue=("${queue[@]:1}")
    for lib in $(needed "$f"); do
      [[ -n "${seen[$lib]:-}" ]] && continue
      seen[$lib]=1
      echo "$lib"
      for d in "$sysroot/usr/lib/$triple" "$sysroot/lib/$triple" "$sysroot/usr/lib"; do
        path="$d/$lib"
        if [[ -e "$path" ]]; then queue+=("$(readlink -f "$path")"); break; fi
      done
    done
  done
}

status=0
for exe in shoal-vision shoal-controller shoal-camera; do
  bin="$dir/bin/$exe"
  if [[ ! -x "$bin" ]]; then echo "check-robot-deps: $bin was not built" >&2; status=1; continue; fi
  got=$(readelf -h "$bin" | sed -n 's/^ *Machine: *//p')
  if [[ "$got" != "$machine" ]]; then
    echo "check-robot-deps: $exe is built for '$got', not $arch ($machine)" >&2; status=1; continue
  fi
  if [[ "$arch" == armel ]] && ! readelf -h "$bin" | grep -q 'soft-float ABI'; then
    echo "check-robot-deps: $exe does not use armel's soft-float ABI" >&2; status=1; continue
  fi
  if [[ "$arch" == "$host_arch" ]]; then
    libs=$(ldd "$bin" | awk '{print $1}')
  else
    [[ -d "$sysroot/usr/lib/$triple" ]] || {
      echo "check-robot-deps: no sysroot at $sysroot to follow $exe's libraries" >&2; exit 1; }
    libs=$(closure "$bin")
  fi
  pattern=$forbidden
  [[ $exe == shoal-camera ]] && pattern=$forbidden_camera
  if grep -E "$pattern" <<<"$libs"; then
    echo "check-robot-deps: $exe ($arch) loads a simulator-only library" >&2
    status=1
  else
    echo "check-robot-deps: $exe ($arch, $(wc -l <<<"$libs") libraries) loads no Bullet, OSMesa or GL"
  fi
done
exit $status
