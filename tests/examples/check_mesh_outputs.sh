#!/usr/bin/env bash
# Meshes a scene with fdem and checks that the three outputs exist and every check passed.
# Usage: check_mesh_outputs.sh FDEM SCENE OUT_DIR
set -eu
fdem=$1 scene=$2 out=$3
rm -rf "$out"
"$fdem" mesh "$scene" --out "$out"
for f in mesh.msh mesh_preview.vtu mesh_report.json; do
  [[ -s "$out/$f" ]] || { echo "FAIL: $out/$f missing or empty" >&2; exit 1; }
done
head -c 20 "$out/mesh.msh" | grep -q '^\$MeshFormat' || { echo "FAIL: mesh.msh is not a gmsh file" >&2; exit 1; }
grep -q '"checks_passed": true' "$out/mesh_report.json" || { echo "FAIL: a mesh check failed" >&2; exit 1; }
grep -q '<VTKFile type="UnstructuredGrid"' "$out/mesh_preview.vtu" || { echo "FAIL: preview is not a .vtu" >&2; exit 1; }
ls -A "$out" | grep -q '^\.tmp' && { echo "FAIL: temporary files left in $out" >&2; exit 1; }
echo "ok: $scene"
