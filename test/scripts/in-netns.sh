#!/usr/bin/env bash
# Runs a command in a private network namespace with loopback up and multicast routed on it, so
# that LCM's udpm traffic never leaves the machine and parallel tests cannot hear each other.
# As root it uses a plain network namespace; otherwise a user namespace mapped to root.
set -euo pipefail
if [[ $# -eq 0 ]]; then echo "usage: in-netns.sh CMD [ARGS...]" >&2; exit 2; fi
if [[ "${SHOAL_IN_NETNS:-}" == 1 ]]; then exec "$@"; fi
flags=(--net)
if [[ $(id -u) -ne 0 ]]; then flags=(--user --map-root-user --net); fi
exec unshare "${flags[@]}" env SHOAL_IN_NETNS=1 bash -c \
  'ip link set lo up && ip route add 224.0.0.0/4 dev lo && exec "$@"' in-netns "$@"
