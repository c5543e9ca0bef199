#!/usr/bin/env bash
# Installs what is missing, builds fdem (Release) and runs a scene: meshes it and, for 2D scenes,
# solves it and writes the `fdem post` report (numbers, pictures, fragment and crack tables). By default the built-in example examples/laminate_2d_ball.yaml.
# Usage: ./run.sh [SCENE.yaml]
set -euo pipefail
root=$(cd "$(dirname "$0")" && pwd)
scene=${1:-$root/examples/laminate_2d_ball.yaml}
"$root/.ci/build.sh"
fdem="$root/build/bin/fdem"
name=$(basename "$scene" .yaml)
out="$root/out/$name"
"$fdem" check "$scene"
"$fdem" mesh "$scene" --out "$out/mesh"
if grep -Eq '^\s*dimension:\s*2d' "$scene"; then
  "$fdem" solve "$scene" --mesh "$out/mesh/mesh.msh" --out "$out/results"
  "$fdem" post "$out/results" --out "$out/report"
fi
echo
echo "outputs of $name:"
for f in "$out"/mesh/* "$out"/results/frames.pvd "$out"/results/cracks.pvd "$out"/results/cracks.vtu \
         "$out"/results/*.csv "$out"/results/run.json "$out"/report/report.md "$out"/report/report.json; do
  [[ -e "$f" ]] && echo "  $f"
done
[[ -e "$out/report/report.md" ]] && echo "report: $out/report/report.md (pictures beside it)"
if [[ -e "$out/results/cracks.pvd" ]]; then
  echo "open $out/results/frames.pvd (colour by fragment) and $out/results/cracks.pvd in ParaView"
else
  echo "open $out/mesh/mesh_preview.vtu and $out/results/frames.pvd in ParaView"
fi
