#!/usr/bin/env bash
# A solve into the folder of a longer earlier run: none of that run's frames, cracks or logs stay
# (frames.pvd and the frame files agree, the files of the run's kind only; other files are left).
# Usage: reliability_shorter_solve.sh FDEM FIXTURE_DIR WORK_DIR
set -eu
fdem=$1 fixture=$2 work=$3
. "$(dirname "$0")/reliability_common.sh"
rm -rf "$work"
mkdir -p "$work"
results="$work/results"
sed 's/end_time: 2 us/end_time: 5 us/' "$fixture/scene.yaml" >"$work/long.yaml"
"$fdem" -q solve "$work/long.yaml" --mesh "$fixture/mesh/mesh.msh" --out "$results" --threads 1
[[ -f "$results/frame_00005.vtu" ]] || fail "the long run has no frame 5"
# As a fracturing run would have left them, and a file of the user's.
cp "$results/frame_00005.vtu" "$results/cracks_00005.vtu"
cp "$results/frame_00005.vtu" "$results/cracks.vtu"
echo '<VTKFile/>' >"$results/cracks.pvd"
echo notes >"$results/notes.txt"
"$fdem" -q solve "$fixture/scene.yaml" --mesh "$fixture/mesh/mesh.msh" --out "$results" --threads 1
listed=$(grep -c '<DataSet' "$results/frames.pvd")
files=$(ls "$results" | grep -c '^frame_[0-9]*\.vtu$')
[[ $listed -eq 3 && $files -eq 3 ]] || fail "frames.pvd lists $listed frames, $files frame files: $(ls "$results")"
for f in cracks_00005.vtu cracks.vtu cracks.pvd; do
  [[ ! -e "$results/$f" ]] || fail "$f of the earlier run is still there"
done
[[ -f "$results/notes.txt" ]] || fail "a file the solve does not write was removed"
python3 - "$results/run.json" "$results/energy.csv" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert r["status"] == "completed" and abs(r["simulated_time"] - 2e-6) < 1e-8, r["simulated_time"]
last = open(sys.argv[2]).read().split()[-1].split(",")[0]
assert abs(float(last) - 2e-6) < 1e-8, last
PY
echo "ok: the shorter run left none of the longer one's outputs"
