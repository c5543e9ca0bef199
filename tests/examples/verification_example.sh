#!/usr/bin/env bash
# examples/verification.yaml at a tiny size: copies the examples into OUT_DIR, edits the copy
# (sed expressions: coarser meshes, shorter runs, fewer cases), runs `fdem run` on it, and checks
# that verification.md and verification.json list every study and every case, with the case's
# figures and errors, and that each study has its comparison.
# Usage: verification_example.sh FDEM EXAMPLES_DIR OUT_DIR [SED_EXPRESSION...]
set -eu
fdem=$1 examples=$2 out=$3
shift 3
rm -rf "$out"
mkdir -p "$out"
cp "$examples"/*.yaml "$out/"
copy="$out/verification.yaml"
for expression in "$@"; do
  sed -i "$expression" "$copy"
done
"$fdem" check "$copy"
"$fdem" run "$copy" --out "$out/run" --jobs 2
python3 - "$out/run" "$copy" <<'PY'
import json, os, sys
d, workflow = sys.argv[1], sys.argv[2]
fail = []
v = json.load(open(f"{d}/verification.json"))
md = open(f"{d}/verification.md").read()
names = [s["name"] for s in v["studies"]]
if names != ["hertz_mesh", "hertz_penalty", "energy_dt", "fracture_mesh",
             "fracture_mesh_intrinsic", "fracture_mesh_p5"]:
    fail.append(f"studies {names}")
for s in v["studies"]:
    m = json.load(open(f"{d}/{s['name']}/manifest.json"))
    cases = [c["name"] for c in m["cases"]]
    if [c["name"] for c in s["cases"]] != cases: fail.append(f"{s['name']}: cases differ from its manifest")
    if len(cases) < 2: fail.append(f"{s['name']}: {len(cases)} case(s)")
    if not os.path.isfile(f"{d}/{s['name']}/comparison.json"): fail.append(f"{s['name']}: no comparison")
    if f"## {s['name']}" not in md: fail.append(f"verification.md lacks study {s['name']}")
    for c in s["cases"]:
        if f"| {c['name']} | done |" not in md: fail.append(f"verification.md lacks {s['name']}/{c['name']}")
        if c["status"] != "done": fail.append(f"{s['name']}/{c['name']}: {c['status']}")
        if not (c["solve_seconds"] or 0) > 0: fail.append(f"{s['name']}/{c['name']}: no solve time")
        if not (c["dt"] or 0) > 0: fail.append(f"{s['name']}/{c['name']}: no dt")
        for figure, e in c["errors"].items():
            if e["value"] is None: fail.append(f"{s['name']}/{c['name']}: no {figure}")
            if e["error"] is None: fail.append(f"{s['name']}/{c['name']}: no error of {figure}")
    refs = [c["name"] for c in s["cases"] if any(e["is_reference"] for e in c["errors"].values())]
    finest = [e for e in s["errors"] if e["against"] == "finest"]
    if finest and len(refs) != 1: fail.append(f"{s['name']}: reference cases {refs}")
# The Hertz half-width is compared with the closed form, not with another case.
hertz = v["studies"][0]
if [e["against"] for e in hertz["errors"]][0] != "hertz_line_contact": fail.append("hertz_mesh errors")
for c in hertz["cases"]:
    e = c["errors"]["contact_half_width"]
    if e["is_reference"] or not e["reference"] or e["reference"] <= 0: fail.append(f"hertz {c['name']}: {e}")
    # ... measured from the solver's step averages, not from frame snapshots.
    r = json.load(open(f"{d}/hertz_mesh/{c['name']}/report/report.json"))
    peak = r["impact"].get("peak_contact")
    if not peak or not r["impact"].get("force_averaged"): fail.append(f"hertz {c['name']}: no averaged contact peak")
    elif abs(peak["half_width"] - e["value"]) > 1e-12 * peak["half_width"]: fail.append(f"hertz {c['name']}: half-width not from peak_contact")
# The penalty changes the time step.
dts = [c["dt"] for c in v["studies"][1]["cases"]]
if not dts[0] > dts[-1]: fail.append(f"hertz_penalty dt {dts}")
if fail:
    print("FAIL:", "; ".join(fail), file=sys.stderr); sys.exit(1)
print("ok:", ", ".join(f"{s['name']} ({len(s['cases'])} cases)" for s in v["studies"]))
PY
