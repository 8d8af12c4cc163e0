#!/usr/bin/env bash
# Lets this machine's kernel run ARM programs through qemu-user (binfmt_misc), as a root of
# another architecture needs when its own programs run in it (apt-get inside an arm64 root).
# Mounts binfmt_misc if it is not, and registers Debian's qemu-user-static handlers with the F
# flag (the interpreter is opened now, so it works inside a chroot too). Needs root.
# Usage: scripts/binfmt-register.sh arm64|armel ...
set -euo pipefail
sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then sudo_cmd=(sudo); fi
fs=/proc/sys/fs/binfmt_misc
if [[ ! -e $fs/register ]]; then "${sudo_cmd[@]}" mount -t binfmt_misc binfmt_misc $fs; fi
for arch in "$@"; do
  case "$arch" in
    arm64) name=qemu-aarch64 ;;
    armel) name=qemu-arm ;;
    *) echo "binfmt-register: unknown architecture '$arch'" >&2; exit 2 ;;
  esac
  conf=/usr/lib/binfmt.d/$name.conf
  [[ -f $conf ]] || { echo "binfmt-register: no $conf (install qemu-user-static)" >&2; exit 1; }
  if [[ ! -e $fs/$name ]]; then "${sudo_cmd[@]}" sh -c "cat '$conf' > $fs/register"; fi
  grep -q '^enabled' $fs/$name || { echo "binfmt-register: $name is registered but disabled" >&2; exit 1; }
done
