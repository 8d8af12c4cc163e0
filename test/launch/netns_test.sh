#!/usr/bin/env bash
# shoal-netns makes the namespace every multi-process test runs in: only loopback, up, with
# multicast routed on it; the command's exit status comes through; inside one already it does
# not nest. Usage: netns_test.sh BIN_DIR
set -euo pipefail
bin=$1
export PATH=$PATH:/usr/sbin:/sbin
# A cross build's shoal-netns runs under qemu-user (SHOAL_EMULATOR, empty in native builds).
netns=(${SHOAL_EMULATOR:-} "$bin/shoal-netns")
out=$(env -u SHOAL_IN_NETNS "${netns[@]}" sh -c 'ip -o link; echo ROUTES; ip route show table all')
links=$(sed -n '1,/^ROUTES$/p' <<<"$out" | grep -v '^ROUTES$')
[[ $(wc -l <<<"$links") -eq 1 && $links == *": lo: "* && $links == *UP* ]] || {
  echo "FAIL: want loopback alone and up, got: $links"; exit 1; }
grep -q '^multicast 224.0.0.0/4 dev lo\|^224.0.0.0/4 dev lo' <<<"$out" || {
  echo "FAIL: no multicast route on lo: $out"; exit 1; }
set +e
env -u SHOAL_IN_NETNS "${netns[@]}" sh -c 'exit 7'
rc=$?
set -e
[[ $rc -eq 7 ]] || { echo "FAIL: exit status $rc, want 7"; exit 1; }
# Nested: the inner one runs its command in the outer namespace (an address added there is seen).
nested=$(env -u SHOAL_IN_NETNS "${netns[@]}" sh -c \
  "ip addr add 10.254.0.9/32 dev lo && ${netns[*]} ip -o addr")
grep -q 10.254.0.9 <<<"$nested" || { echo "FAIL: the inner shoal-netns made another namespace"; exit 1; }
if "${netns[@]}" 2>/dev/null; then echo "FAIL: no command, yet status 0"; exit 1; fi
echo "netns_test: ok"
