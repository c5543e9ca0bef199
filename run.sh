#!/usr/bin/env bash
# Installs what is missing, builds fdem (Release) and runs the main job: a workflow, by default
# the built-in examples/quickstart.yaml (a small laminated-glass impact meshed, solved and reported
# in about 30 s on 2 cores once built), with `fdem run`. Given a scene instead of a workflow, it meshes
# and solves it and writes the `fdem post` report (2D or 3D).
# Usage: ./run.sh [WORKFLOW.yaml | SCENE.yaml]
set -euo pipefail
root=$(cd "$(dirname "$0")" && pwd)
input=${1:-$root/examples/quickstart.yaml}
"$root/.ci/build.sh"
fdem="$root/build/bin/fdem"
name=$(basename "$input" .yaml)
out="$root/out/$name"
"$fdem" check "$input"
if grep -Eq '^scene:' "$input"; then
  # A workflow: every case end to end; a second run skips what did not change.
  "$fdem" run "$input" --out "$out"
  echo
  echo "outputs of $name in $out:"
  echo "  $out/manifest.json (what ran, with which inputs, how long)"
  [[ -e "$out/comparison.md" ]] && echo "  $out/comparison.md (one row per case; plots when there are several)"
  for report in "$out"/*/report/report.md; do
    [[ -e "$report" ]] && echo "report: $report (pictures beside it; numbers in report.json)"
  done
  exit 0
fi
"$fdem" mesh "$input" --out "$out/mesh"
"$fdem" solve "$input" --mesh "$out/mesh/mesh.msh" --out "$out/results"
"$fdem" post "$out/results" --out "$out/report"
echo
echo "outputs of $name:"
for f in "$out"/mesh/* "$out"/results/frames.pvd "$out"/results/cracks.pvd "$out"/results/cracks.vtu \
         "$out"/results/*.csv "$out"/results/run.json "$out"/report/report.md "$out"/report/report.json; do
  if [[ -e "$f" ]]; then echo "  $f"; fi
done
if [[ -e "$out/report/report.md" ]]; then echo "report: $out/report/report.md (pictures beside it)"; fi
if [[ -e "$out/results/cracks.pvd" ]]; then
  echo "open $out/results/frames.pvd (colour by fragment) and $out/results/cracks.pvd in ParaView"
else
  echo "open $out/mesh/mesh_preview.vtu and $out/results/frames.pvd in ParaView"
fi
