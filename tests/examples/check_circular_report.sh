#!/usr/bin/env bash
# Reports a solved circular pane (examples/circular_pane_3d.yaml at a small size) with `fdem post`
# and checks the 3D report: dimension 3, a contact force, the back face deflected downward, mass
# conserved (an elastic run: no cracks, one piece).
# Usage: check_circular_report.sh FDEM DIR (DIR/results from solve_example.sh; the report goes
# to DIR/report)
set -eu
fdem=$1 dir=$2
rm -rf "$dir/report"
"$fdem" -q post "$dir/results" --out "$dir/report" --no-pictures
python3 - "$dir/report/report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
s = r["impact_summary"]
fail = []
if r.get("dimension") != 3: fail.append(f"dimension {r.get('dimension')}")
if not s["peak_contact_force"] > 0: fail.append("no contact force")
if not s["max_back_face_deflection"] > 0: fail.append(f"back face not deflected ({s['max_back_face_deflection']})")
if not r["mass_conservation"]["conserved"]: fail.append("mass not conserved")
if fail:
    print("FAIL: " + "; ".join(fail), file=sys.stderr)
    sys.exit(1)
print(f"ok: peak contact force {s['peak_contact_force']:.4g} N, largest back-face deflection "
      f"{s['max_back_face_deflection']:.3g} m")
PY
