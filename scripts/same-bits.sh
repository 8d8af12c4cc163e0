#!/usr/bin/env bash
# Two builds, the same bits? Runs every scenario in config/scenarios/ in process with each
# build's shoal-sim (analytic for its whole duration, rendered for RENDERED_S simulated seconds),
# and prints per run the two final state hashes and shoal-log compare's verdict (its first line)
# over the truth and every robot channel (RUN_INFO names the version, so it is left out; an
# in-process log has no SHOAL_TICK, and compare fails on a name that matches no channel).
# --skip-images leaves the camera images (CAM_LEFT, CAM_RIGHT) out of the comparison, for two
# builds that render differently by design but must agree on everything else: truth, depths,
# estimates, blob records, fin commands.
# usage: scripts/same-bits.sh [--skip-images] OLD_BIN_DIR NEW_BIN_DIR [OUT_DIR]
#        (exit 1 if any run differs)
set -euo pipefail
channels='SHOAL_(TRUTH|R[0-9]+_.*)'
if [ "${1:-}" = --skip-images ]; then
  channels='SHOAL_(TRUTH|R[0-9]+_(?!CAM_).*)'  # ECMAScript lookahead, as shoal-log reads it
  shift
fi
old=$1 new=$2 out=${3:-out/same-bits}
rendered_s=${RENDERED_S:-40}
mkdir -p "$out"
status=0
printf '%-22s %-9s %-18s %-18s %s\n' scenario perception old-hash new-hash compare
for sc in config/scenarios/*.yaml; do
  name=$(basename "$sc" .yaml)
  for perception in analytic rendered; do
    dur=()
    [ "$perception" = rendered ] && dur=(--duration "$rendered_s")
    for tag in old new; do
      bin=$old; [ "$tag" = new ] && bin=$new
      "$bin/shoal-sim" --scenario "$sc" --in-process --perception "$perception" "${dur[@]}" \
        --log "$out/$tag-$name-$perception.lcmlog" > "$out/$tag-$name-$perception.txt" 2>&1
    done
    h_old=$(grep -o 'final state hash [0-9a-f]*' "$out/old-$name-$perception.txt" | awk '{print $4}')
    h_new=$(grep -o 'final state hash [0-9a-f]*' "$out/new-$name-$perception.txt" | awk '{print $4}')
    verdict=$("$new/shoal-log" compare "$out/old-$name-$perception.lcmlog" \
      "$out/new-$name-$perception.lcmlog" --channels "$channels" 2>&1 | head -n 1) || true
    case "$verdict" in *identical*) ;; *) status=1 ;; esac
    [ "$h_old" = "$h_new" ] || status=1
    printf '%-22s %-9s %-18s %-18s %s\n' "$name" "$perception" "$h_old" "$h_new" "${verdict#shoal-log compare: }"
  done
done
exit $status
