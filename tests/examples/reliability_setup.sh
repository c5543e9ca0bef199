#!/usr/bin/env bash
# The shared inputs of the output reliability cases: tests/data/small_2d.yaml cut to 2 us
# (FIXTURE/scene.yaml), its mesh (FIXTURE/mesh) and a completed solve (FIXTURE/results).
# Usage: reliability_setup.sh FDEM SMALL_SCENE FIXTURE_DIR
set -eu
fdem=$1 scene=$2 work=$3
. "$(dirname "$0")/reliability_common.sh"
rm -rf "$work"
mkdir -p "$work"
short_scene "$scene" "2 us" "$work/scene.yaml"
"$fdem" -q mesh "$work/scene.yaml" --out "$work/mesh"
"$fdem" -q solve "$work/scene.yaml" --mesh "$work/mesh/mesh.msh" --out "$work/results" --threads 1
grep -q '"status": "completed"' "$work/results/run.json" || fail "the fixture's solve did not complete"
