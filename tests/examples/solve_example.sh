#!/usr/bin/env bash
# Meshes and solves an example at a small size (sed edits of the scene), then checks the results:
# frames.pvd with >= 2 frames, an energy balance error below a bound, a contact force pulse in
# impactor.csv, run.json.
# Usage: solve_example.sh FDEM SCENE OUT_DIR MAX_BALANCE_ERROR [SED_EXPRESSION...]
set -eu
fdem=$1 scene=$2 out=$3 max_error=$4
shift 4
rm -rf "$out"
mkdir -p "$out"
small="$out/scene.yaml"
cp "$scene" "$small"
for expr in "$@"; do sed -i -e "$expr" "$small"; done
"$fdem" -q mesh "$small" --out "$out/mesh"
"$fdem" solve "$small" --mesh "$out/mesh/mesh.msh" --out "$out/results"
r="$out/results"
frames=$(grep -c '<DataSet' "$r/frames.pvd")
[[ $frames -ge 2 ]] || { echo "FAIL: $frames frames" >&2; exit 1; }
for f in $(sed -n 's/.*file="\([^"]*\)".*/\1/p' "$r/frames.pvd"); do
  [[ -s "$r/$f" ]] || { echo "FAIL: frame $f missing" >&2; exit 1; }
done
worst=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) if ($i == "balance_error") c = i; next }
  { e = $c + 0; if (e > w) w = e } END { if (!c) exit 1; printf "%.3g", w + 0 }' "$r/energy.csv")
awk -v w="$worst" -v m="$max_error" 'BEGIN { exit !(w < m) }' || { echo "FAIL: energy balance error $worst >= $max_error" >&2; exit 1; }
# The contact force along the impact axis, by its column's name: force_y in 2D (N/m), force_z in
# 3D (N; its column 3 is position_y).
peak=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) { if ($i == "force_y") y = i; if ($i == "force_z") z = i }
  c = z ? z : y; next } { f = $c + 0; if (f > p) p = f } END { if (!c) exit 1; printf "%.6g", p + 0 }' \
  "$r/impactor.csv") || { echo "FAIL: impactor.csv has no force_y or force_z column" >&2; exit 1; }
unit=$(head -n 1 "$r/impactor.csv" | grep -q force_z && echo N || echo N/m)
awk -v p="$peak" 'BEGIN { exit !(p > 0) }' || { echo "FAIL: no contact force in impactor.csv" >&2; exit 1; }
grep -q '"status": "completed"' "$r/run.json" || { echo "FAIL: run.json does not say completed" >&2; exit 1; }
echo "ok: $frames frames, energy balance error $worst, peak contact force $peak $unit"
