#!/usr/bin/env bash
# Checks a `fdem post` report of a fracturing 3D laminate run: report.json says dimension 3, has
# cracks in the named plies with their classes and areas, fragments with volume-equivalent
# diameters, the cone's 22-degree reference, mass conserved, a contact force, an EN 12150 entry
# per glass ply; the CSV headers; and, with pictures, every picture a PNG that report.md shows.
# Usage: [POST_CRACKED_PLIES="outer ..."] check_report3d.sh DIR
source "$(dirname "$0")/report_checks_common.sh"  # $report, its files, report_json_checks
report_json_checks <<'PY'
if r.get("dimension") != 3: fail.append(f"dimension {r.get('dimension')}")
c = r["cracks"]
if not c["broken_triangles"] > 0: fail.append("no broken crack triangles")
for ply in os.environ.get("POST_CRACKED_PLIES", "").split():
    p = c["per_ply"].get(ply)
    if p is None or not sum(p["area_per_class"].values()) > 0: fail.append(f"no crack area in {ply}")
    elif "radial" not in p: fail.append(f"no radial entry in {ply}")
if abs(r["cone"]["reference_angle_deg"] - 22) > 1e-6: fail.append("cone reference angle")
f = r["fragments"]
if not f["pieces"] >= 2: fail.append(f"{f['pieces']} pieces")
for ply, entry in f["per_ply"].items():
    if "en12150" not in entry: fail.append(f"no en12150 for {ply}")
if not r["mass_conservation"]["conserved"]: fail.append("mass not conserved")
if not r["impact_summary"]["peak_contact_force"] > 0: fail.append("no contact force")
for picture in r.get("pictures", []):
    name = picture["file"]
    path = f"{d}/{name}"
    if not os.path.exists(path) or open(path, "rb").read(8) != b"\x89PNG\r\n\x1a\n":
        fail.append(f"picture {name} not a PNG")
    if name not in open(f"{d}/report.md").read(): fail.append(f"report.md does not show {name}")
if fail:
    print("FAIL: " + "; ".join(fail), file=sys.stderr)
    sys.exit(1)
print(f"ok: {c['broken_triangles']} broken crack triangles, {f['pieces']} pieces, cone {r['cone']['verdict']}")
PY
head -1 "$report/fragments.csv" | grep -q "^piece,ply,brittle,cells,volume,mass,equivalent_diameter" ||
  { echo "FAIL: fragments.csv header" >&2; exit 1; }
head -1 "$report/cracks.csv" | grep -q "^triangle,ply,kind,class,broken,area" ||
  { echo "FAIL: cracks.csv header" >&2; exit 1; }
