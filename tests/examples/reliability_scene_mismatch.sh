#!/usr/bin/env bash
# A scene solved on the mesh of another (the same ply names, other dimensions): exit 2 naming the
# mesh, the scene's key and both values, nothing written. KIND: ply_thickness (the outer ply
# 8 mm on a 3 mm mesh), span, impactor_radius, impactor_gap.
# Usage: reliability_scene_mismatch.sh FDEM FIXTURE_DIR WORK_DIR KIND
set -eu
fdem=$1 fixture=$2 work=$3 kind=$4
here=$(dirname "$0")
. "$here/reliability_common.sh"
rm -rf "$work"
mkdir -p "$work"
case $kind in
  ply_thickness) edit='0,/thickness: 3 mm/s//thickness: 8 mm/' pattern='geometry.plies\[0\].thickness .*is 8 mm in the scene, 3 mm in the mesh' ;;
  span) edit='s/span: 40 mm/span: 50 mm/' pattern='geometry.span is 50 mm in the scene, 40 mm' ;;
  impactor_radius) edit='s/radius: 2 mm, material: steel/radius: 3 mm, material: steel/' pattern='impactor.radius.*a disc of radius 3 mm centred at x = 0 m, y = 9.86 mm in the scene, a body whose surface is 1\.0' ;;
  impactor_gap) edit='s/gap: 0.1 mm/gap: 0.5 mm/' pattern='impactor.gap.*centred at x = 0 m, y = 9.26 mm in the scene' ;;
  *) fail "unknown kind $kind" ;;
esac
sed "$edit" "$fixture/scene.yaml" >"$work/scene.yaml"
! cmp -s "$fixture/scene.yaml" "$work/scene.yaml" || fail "the edit '$edit' changed nothing"
"$here/cli_case.sh" 2 "mesh.msh: is not the mesh of the scene .*$pattern" "$work/results" -- \
  "$fdem" solve "$work/scene.yaml" --mesh "$fixture/mesh/mesh.msh" --out "$work/results"
