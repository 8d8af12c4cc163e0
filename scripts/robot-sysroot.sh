#!/usr/bin/env bash
# Makes the target root a robot-side cross build compiles and links against, and that qemu-user
# runs its programs on: the target architecture's Debian 12 -dev packages of the robot side,
# unpacked (mmdebstrap --variant=extract: no maintainer scripts, so no emulation needed).
# A no-op when DIR already holds a root of the same package list.
# Usage: scripts/robot-sysroot.sh arm64|armel DIR
set -euo pipefail
arch=${1:?usage: robot-sysroot.sh arm64|armel DIR}
dir=${2:?usage: robot-sysroot.sh arm64|armel DIR}
case "$arch" in
  arm64|armel) ;;
  *) echo "robot-sysroot: unknown architecture '$arch' (arm64 or armel)" >&2; exit 2 ;;
esac

# What the robot side's build and tests link against; the host supplies the compiler
# (crossbuild-essential-ARCH), lcm-gen and python3.
pkgs=(libc6-dev libstdc++-12-dev
  libeigen3-dev libyaml-cpp-dev liblcm-dev libglib2.0-dev
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev libopencv-videoio-dev
  libgtest-dev libgmock-dev)
stamp="$arch bookworm ${pkgs[*]}"
if [[ -f "$dir/.shoal-sysroot" && "$(cat "$dir/.shoal-sysroot")" == "$stamp" ]]; then exit 0; fi

echo "robot-sysroot: unpacking Debian 12 $arch packages into $dir"
rm -rf "$dir" "$dir.tmp"
mkdir -p "$(dirname "$dir")"
list=$(IFS=,; echo "${pkgs[*]}")
# The host's own mirrors: bookworm, its updates and security, as apt on the host sees them.
mmdebstrap --quiet --variant=extract --skip=cleanup/apt/cache --architectures="$arch" --include="$list" \
  --components=main bookworm "$dir.tmp" \
  "deb http://deb.debian.org/debian bookworm main" \
  "deb http://deb.debian.org/debian bookworm-updates main" \
  "deb http://deb.debian.org/debian-security bookworm-security main"
# extract fills no dpkg database, so an index of its own: per package, the files it holds and
# its shlibs and symbols files, in var/lib/shoal-dpkg (what make-deb.sh's dpkg-shlibdeps asks).
idx="$dir.tmp/var/lib/shoal-dpkg"
mkdir -p "$idx"
ctl=$(mktemp -d)
for deb in "$dir.tmp"/var/cache/apt/archives/*.deb; do
  pkg=$(dpkg-deb -f "$deb" Package)
  dpkg-deb -c "$deb" | awk '{print $6}' | sed 's|^\./|/|; s|/$||' | grep -v '^$' > "$idx/$pkg.list"
  rm -rf "${ctl:?}"/*
  dpkg-deb -e "$deb" "$ctl"
  for f in shlibs symbols; do if [[ -f "$ctl/$f" ]]; then cp "$ctl/$f" "$idx/$pkg.$f"; fi; done
done
rm -rf "$ctl"
# qemu-user -L looks a path up in the sysroot first: a /dev or /tmp there would hide the host's
# (a program listing /dev/shm would see the sysroot's, empty). Keep the files and the index.
rm -rf "$dir.tmp"/{dev,tmp,proc,sys,run} "$dir.tmp"/var/{cache,log,tmp,run,lock}
# The links update-alternatives would have made (maintainer scripts did not run): BLAS and
# LAPACK, which OpenCV's videoio reaches through GDAL, relative so they hold inside the root.
case "$arch" in arm64) triple=aarch64-linux-gnu ;; armel) triple=arm-linux-gnueabi ;; esac
for lib in blas/libblas.so.3 lapack/liblapack.so.3; do
  if [[ -e "$dir.tmp/usr/lib/$triple/$lib" ]]; then ln -sfn "$lib" "$dir.tmp/usr/lib/$triple/${lib#*/}"; fi
done
echo "$stamp" > "$dir.tmp/.shoal-sysroot"
mv "$dir.tmp" "$dir"
