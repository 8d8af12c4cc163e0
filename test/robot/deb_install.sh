#!/usr/bin/env bash
# The arm64 package on a bare Debian 12 arm64 root: `make-deb.sh` packages this build, apt-get
# installs it into a copy of a minbase root (made once by mmdebstrap under qemu-user and kept,
# untouched, in SHOAL_ROOT_CACHE), taking every dependency from Debian's archive and nothing from
# elsewhere; then the installed shoal-vision and shoal-controller, on the root's own libraries,
# take part in a lockstep run against the host's simulator, whose truth must equal the host's
# in-process run bit for bit. Needs root (binfmt_misc, chroot).
# Usage: deb_install.sh HOST_BIN ROBOT_BUILD ARCH SCENARIO DURATION_S
set -euo pipefail
host=$1 build=$2 arch=$3 scenario=$4 duration=$5
SHOAL_BIN=$host source "$(dirname "$0")/../e2e/lib.sh"
src=$(cd "$(dirname "$0")/../.." && pwd)
[[ $(id -u) -eq 0 ]] || fail "needs root (binfmt_misc, chroot)"
bash "$src/scripts/binfmt-register.sh" "$arch"

# The pristine root, made once per machine.
cache=${SHOAL_ROOT_CACHE:-/var/cache/shoal}
pristine="$cache/bookworm-$arch-minbase"
mirrors=("deb http://deb.debian.org/debian bookworm main"
         "deb http://deb.debian.org/debian bookworm-updates main"
         "deb http://deb.debian.org/debian-security bookworm-security main")
if [[ ! -f "$pristine/.shoal-root" ]]; then
  echo "deb_install: making a bare Debian 12 $arch root in $pristine (once per machine)"
  rm -rf "$pristine" "$pristine.tmp"
  mkdir -p "$cache"
  mmdebstrap --quiet --variant=minbase --architectures="$arch" bookworm "$pristine.tmp" "${mirrors[@]}"
  touch "$pristine.tmp/.shoal-root"
  mv "$pristine.tmp" "$pristine"
fi
root="$WORK/root"
cp -a "$pristine" "$root"

deb=$(bash "$src/scripts/make-deb.sh" "$arch" "$build" | sed -n 's/^make-deb: \([^ ]*\.deb\) .*/\1/p')
[[ -f "$deb" ]] || fail "make-deb.sh wrote no package"
cp "$deb" "$root/tmp/"
cp /etc/resolv.conf "$root/etc/resolv.conf"
# The root's own sources: Debian's archive only.
if grep -rhv '^\s*\(#\|$\)' "$root/etc/apt/sources.list" "$root"/etc/apt/sources.list.d/ 2>/dev/null |
   grep -v 'deb.debian.org'; then fail "the root has sources outside Debian"; fi
in_root() { chroot "$root" env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin DEBIAN_FRONTEND=noninteractive "$@"; }
in_root apt-get update -qq
in_root apt-get install -y -qq --no-install-recommends "/tmp/$(basename "$deb")" > "$WORK/apt.log" ||
  { cat "$WORK/apt.log"; fail "apt-get install of $(basename "$deb") failed"; }
# Every installed package but ours comes from an archive apt knows (Debian's).
local_pkgs=$(in_root apt list --installed 2>/dev/null | grep ',local\]' | cut -d/ -f1 || true)
[[ "$local_pkgs" == shoal-robot ]] || fail "installed from outside Debian's archive: $local_pkgs"
for exe in shoal-camera shoal-vision shoal-controller shoal-robot; do
  [[ -x "$root/usr/bin/$exe" ]] || fail "the package installed no /usr/bin/$exe"
done
[[ -f "$root/lib/systemd/system/shoal-robot@.service" ]] || fail "no shoal-robot@.service"
in_root /usr/bin/shoal-robot --config /usr/share/doc/shoal-robot/examples/robot-1.yaml --robot 2 \
  > "$WORK/wrong-id.txt" 2>&1 && fail "shoal-robot took a file of another robot"
grep -q "robot-1.yaml is robot 1's" "$WORK/wrong-id.txt" || { cat "$WORK/wrong-id.txt"; fail "no clear message"; }
echo "deb_install: $(basename "$deb") installed with $(grep -c . <<<"$(in_root dpkg-query -W)") packages in the root"

# In the loop: the root's programs on the root's libraries against the host's simulator.
# (apt-get needed the network; the run goes into a private network namespace of its own.)
"$host/shoal-sim" --scenario "$scenario" --in-process --duration "$duration" --quiet \
  --log "$WORK/host.lcmlog"
"$host/shoal-netns" "$host/shoal-run" --scenario "$scenario" --duration "$duration" --quiet --out "$WORK" \
  --robot-bin "$root/usr/bin" --robot-sysroot "$root" --log "$WORK/root.lcmlog"
out=$("$host/shoal-log" compare "$WORK/host.lcmlog" "$WORK/root.lcmlog" --channels SHOAL_TRUTH) ||
  { echo "$out"; fail "the installed programs' run differs from the host's"; }
echo "deb_install: $(basename "$scenario" .yaml) truth: $out"
[[ $out =~ \(([0-9]+)\ messages ]] && (( BASH_REMATCH[1] > 0 )) || fail "nothing compared"
echo PASS
