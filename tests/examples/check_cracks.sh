#!/usr/bin/env bash
# Checks the fracture outputs of a solved scene: cracks.vtu and cracks.pvd, the `fragment` and
# `damage` arrays in the last frame, and broken crack joints in each named ply (run.json's
# fracture.broken_by_ply).
# Usage: check_cracks.sh RESULTS_DIR PLY...
set -eu
r=$1
shift
for f in cracks.vtu cracks.pvd; do
  [[ -s "$r/$f" ]] || { echo "FAIL: $r/$f missing" >&2; exit 1; }
done
last=$(sed -n 's/.*file="\([^"]*\)".*/\1/p' "$r/frames.pvd" | tail -1)
for a in fragment damage; do
  grep -q "Name=\"$a\"" "$r/$last" || { echo "FAIL: no $a array in $last" >&2; exit 1; }
done
grep -q 'Name="break_time"' "$r/cracks.vtu" || { echo "FAIL: cracks.vtu has no break_time" >&2; exit 1; }
for ply in "$@"; do
  # run.json is indented: "broken_by_ply": { "<ply>": { "crack": N, ... }, ... }
  n=$(awk -v ply="\"$ply\":" '
    /"broken_by_ply"/ { inside = 1; next }
    inside && $1 == ply { current = 1; next }
    inside && current && $1 == "\"crack\":" { gsub(/,/, "", $2); print $2; exit }
    inside && current && /}/ { current = 0 }
    inside && /^    }/ { exit }' "$r/run.json")
  [[ -n "$n" && "$n" -gt 0 ]] || { echo "FAIL: no broken crack joints in ply '$ply'" >&2; exit 1; }
  echo "ok: ply $ply has $n broken crack joints"
done
