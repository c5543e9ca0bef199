#!/usr/bin/env bash
# Installs what is missing, builds fdem (Release) and runs a scene: by default the built-in
# example examples/laminate_2d_ball.yaml. Usage: ./run.sh [SCENE.yaml]
set -euo pipefail
root=$(cd "$(dirname "$0")" && pwd)
scene=${1:-$root/examples/laminate_2d_ball.yaml}
"$root/.ci/build.sh"
name=$(basename "$scene" .yaml)
out="$root/out/$name"
"$root/build/bin/fdem" mesh "$scene" --out "$out/mesh"
echo
echo "outputs of $name:"
for f in "$out"/mesh/*; do echo "  $f"; done
echo "open $out/mesh/mesh_preview.vtu in ParaView; the checks are in $out/mesh/mesh_report.json"
