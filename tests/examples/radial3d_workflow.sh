#!/usr/bin/env bash
# The 3D radial-crack sweep (issue 16) at a small size: examples/radial_cracks_3d.yaml through
# workflow_example.sh (every stage of every case, each report, the comparison), then each case's
# report.json: a 3D report whose glass ply `plate` has its radial count, in the model and in the
# full pane (the sum of its cracks' mirror copies, at least the model's count). With
# RADIAL_MIN_FASTEST=N the fastest case must count at least N radial cracks in the full pane.
# Prints the count per speed.
# Usage: [RADIAL_MIN_FASTEST=N] radial3d_workflow.sh FDEM WORKFLOW OUT_DIR [SED_EXPRESSION...]
set -eu
here=$(cd "$(dirname "$0")" && pwd)
out=$3
"$here/workflow_example.sh" "$@"
python3 - "$out/run" "${RADIAL_MIN_FASTEST:-0}" <<'PY'
import json, sys
d, min_fastest = sys.argv[1], int(sys.argv[2])
m = json.load(open(f"{d}/manifest.json"))
fail, rows = [], []
for c in m["cases"]:
    r = json.load(open(f"{d}/{c['dir']}/report/report.json"))
    if r.get("dimension") != 3:
        fail.append(f"{c['name']}: dimension {r.get('dimension')}"); continue
    v = r["impact_summary"]["impactor_initial_velocity"]
    speed = abs(v[-1]) if isinstance(v, list) else abs(v)
    radial = r["cracks"]["per_ply"]["plate"]["radial"]
    model, full = radial["model_count"], radial["full_pane_count"]
    if not (isinstance(model, int) and isinstance(full, int) and 0 <= model <= full):
        fail.append(f"{c['name']}: counts {model} / {full}")
    elif len(radial["cracks"]) != model or sum(k["full_pane_copies"] for k in radial["cracks"]) != full:
        fail.append(f"{c['name']}: {len(radial['cracks'])} cracks listed for {model}, copies != {full}")
    rows.append((speed, model, full, r["cone"]["found"], r["cracks"]["broken_triangles"]))
rows.sort()
if rows and rows[-1][2] < min_fastest:
    fail.append(f"{rows[-1][2]} radial cracks at {rows[-1][0]:g} m/s, fewer than {min_fastest}")
for speed, model, full, cone, broken in rows:
    print(f"{speed:g} m/s: {model} radial crack(s) in the model, {full} in the full pane, "
          f"{broken} broken facets, cone {'found' if cone else 'not found'}")
if fail:
    print("FAIL:", "; ".join(fail), file=sys.stderr); sys.exit(1)
PY
