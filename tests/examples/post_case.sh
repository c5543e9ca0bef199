#!/usr/bin/env bash
# A `fdem post` case on a damaged copy of a results directory: builds the copy (CASE names what is
# done to it), then runs cli_case.sh on `fdem post COPY --out REPORT`.
# Usage: post_case.sh FDEM RESULTS_DIR WORK_DIR CASE EXPECTED_EXIT PATTERN
set -eu
fdem=$1 results=$2 work=$3 case=$4 expected=$5 pattern=$6
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$work"
mkdir -p "$work"
copy="$work/results"
last_frame() { sed -n 's/.*file="\([^"]*\)".*/\1/p' "$copy/frames.pvd" | tail -1; }
# Renames or retypes one array in a VTK XML file (only its header: the data keep their bytes).
edit_vtu() {
  python3 - "$1" "$2" "$3" <<'PY'
import sys
path, old, new = sys.argv[1], sys.argv[2].encode(), sys.argv[3].encode()
data = open(path, "rb").read()
if old not in data: sys.exit(f"post_case.sh: {old!r} not in {path}")
open(path, "wb").write(data.replace(old, new, 1))
PY
}
case $case in
  missing) copy="$work/nonexistent" ;;
  empty) mkdir -p "$copy" ;;
  *) cp -r "$results" "$copy" ;;
esac
case $case in
  missing | empty | whole) ;;
  no_pvd) rm "$copy/frames.pvd" ;;
  missing_frame) rm "$copy/$(last_frame)" ;;
  missing_array) edit_vtu "$copy/$(last_frame)" 'Name="velocity"' 'Name="vel0city"' ;;
  # Results written before frames carried `density` (and cracks `displacement`): densities come
  # from the scene run.json names, cracks are measured in the current configuration.
  old_results)
    for f in "$copy"/frame_*.vtu; do edit_vtu "$f" 'Name="density"' 'Name="dens1ty"'; done
    for f in "$copy"/cracks*.vtu; do
      if grep -aq 'Name="displacement"' "$f"; then edit_vtu "$f" 'Name="displacement"' 'Name="d1splacement"'; fi
    done
    ;;
  # The same, and the scene is gone: nothing says what the densities were.
  old_results_no_scene)
    for f in "$copy"/frame_*.vtu; do edit_vtu "$f" 'Name="density"' 'Name="dens1ty"'; done
    python3 -c "import json,sys; p=sys.argv[1]; r=json.load(open(p)); r['scene']['file']='/nonexistent/scene.yaml'; json.dump(r, open(p,'w'))" "$copy/run.json"
    ;;
  wrong_type) edit_vtu "$copy/$(last_frame)" 'type="Int32" Name="ply"' 'type="Float32" Name="ply"' ;;
  missing_csv) rm "$copy/impactor.csv" ;;
  # The state before any crack: only the first frame (t = 0) listed, no cracks files.
  no_cracks)
    rm -f "$copy"/cracks*.vtu "$copy/cracks.pvd"
    awk '/<DataSet/ { if (seen++) next } { print }' "$results/frames.pvd" >"$copy/frames.pvd"
    ;;
  *) echo "post_case.sh: unknown case $case" >&2; exit 1 ;;
esac
"$here/cli_case.sh" "$expected" "$pattern" "$work/report" -- "$fdem" post "$copy" --out "$work/report"
if [[ $case == old_results ]]; then
  python3 - "$work/report/report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
ok = (r["scene_used"] and r["mass_conservation"]["conserved"] and r["cracks"]["configuration"] == "current"
      and r["cracks"]["polylines"] > 0 and [p["brittle"] for p in r["plies"]] == [True, False, True])
print(f"old results: scene used {r['scene_used']}, {r['cracks']['configuration']} configuration, "
      f"{r['cracks']['polylines']} cracks, mass {r['mass_conservation']['relative_error']:.2e}")
sys.exit(0 if ok else 1)
PY
fi
if [[ $case == no_cracks ]]; then
  python3 - "$work/report/report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
n = len(r["plies"])
ok = (r["cracks"]["polylines"] == 0 and r["cone"]["verdict"] == "no cone"
      and r["fragments"]["pieces"] == n and r["mass_conservation"]["conserved"])
print(f"no cracks: {r['fragments']['pieces']} pieces for {n} plies, {r['cone']['verdict']}")
sys.exit(0 if ok else 1)
PY
fi
