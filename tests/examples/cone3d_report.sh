#!/usr/bin/env bash
# The 3D Hertzian cone (issue 16) at a small size: examples/hertz_cone_3d.yaml solved by
# solve_example.sh with the given sed edits (a coarser mesh), then `fdem post`; report.json must
# find a cone (`cone.found`, verdict `cone`, cone triangles), give its angle to the surface
# (finite, between the lateral 0 and the vertical 90 deg) and compare it with 22 deg
# (`reference_angle_deg`, `difference_deg` = angle - 22). Prints the angle.
# Usage: cone3d_report.sh FDEM SCENE OUT_DIR MAX_BALANCE_ERROR [SED_EXPRESSION...]
set -eu
here=$(cd "$(dirname "$0")" && pwd)
fdem=$1 out=$3
"$here/solve_example.sh" "$@"
"$fdem" -q post "$out/results" --out "$out/report"
python3 - "$out/report/report.json" <<'PY'
import json, math, sys
r = json.load(open(sys.argv[1]))
c = r["cone"]
fail = []
if r.get("dimension") != 3: fail.append(f"dimension {r.get('dimension')}")
if c.get("found") is not True: fail.append("no cone found")
if c.get("verdict") != "cone": fail.append(f"verdict {c.get('verdict')}")
ref = c.get("reference_angle_deg")
if not isinstance(ref, (int, float)) or abs(ref - 22.0) > 1e-9: fail.append(f"reference {ref}")
a = c.get("angle_deg")
if not isinstance(a, (int, float)) or not math.isfinite(a) or not 0.0 < a < 90.0:
    fail.append(f"angle {a}")
elif abs(c.get("difference_deg", math.nan) - (a - 22.0)) > 1e-9:
    fail.append(f"difference {c.get('difference_deg')} is not angle - 22")
if not c.get("triangles", 0) > 0: fail.append("no cone triangles")
if r["cracks"]["area_per_class"].get("cone", 0) <= 0: fail.append("no cone area")
if fail:
    print("FAIL:", "; ".join(fail), file=sys.stderr); sys.exit(1)
print(f"ok: cone at {a:.1f} deg to the surface (reference 22 deg, difference {a - 22:+.1f}), "
      f"{c['triangles']} triangles, mean facet tilt {c['facet_angle_deg']:.1f} deg, "
      f"from r = {1e3 * c['start_radius']:.2f} mm to {1e3 * c['base_radius']:.2f} mm at "
      f"{1e3 * c['depth']:.2f} mm depth")
PY
