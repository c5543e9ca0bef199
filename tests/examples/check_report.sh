#!/usr/bin/env bash
# Checks a `fdem post` report of a fracturing laminate run: report.json's keys and the values that
# could go wrong (crack length in the outer ply, fragments, mass conservation, contact force,
# deflection, energies, crack path speeds against c_R, the cone's reference), the CSV headers, and that every picture is a rendered PNG
# shown in report.md.
# With POST_EXPECT_CONE=1 the report must name a cone whose flanks are measured (not along mesh
# lines); POST_CRACKED_PLIES="outer inner" names plies that must have cracks.
# Usage: [POST_MIN_GLASS_PIECES=N] [POST_EXPECT_CONE=1] [POST_CRACKED_PLIES=...] check_report.sh DIR
source "$(dirname "$0")/report_checks_common.sh"  # $report, its files, report_json_checks
report_json_checks <<'PY'
for key in ["cracks", "cone", "fragments", "mass_conservation", "impact_summary", "plies", "impact"]:
    if key not in r: fail.append(f"no key {key}")
c = r["cracks"]
outer = r["plies"][0]["name"]
if not c["crack_length_per_ply"][outer] > 0: fail.append(f"no crack length in {outer}")
for k in ["polylines", "branch_points", "total_length", "length_per_class"]: c[k]
cone = r["cone"]
if cone["verdict"] not in ("cone", "no cone"): fail.append("cone verdict")
# A 2D section is not compared with the 3D 22-degree cone (only with a 2D reference of the scene's).
ref = cone["reference_angle_deg"]
if ref is None:
    if "no established 2D reference" not in cone["reference_note"]: fail.append("cone reference note")
elif ref <= 0 or abs(ref - 22) < 1e-6: fail.append(f"cone reference angle {ref}")
f = r["fragments"]
min_pieces = int(os.environ.get("POST_MIN_GLASS_PIECES", "2"))
if not f["glass_pieces"] >= min_pieces: fail.append(f"{f['glass_pieces']} glass pieces, expected >= {min_pieces}")
if not f["glass_pieces"] >= 2: fail.append(f"{f['glass_pieces']} glass pieces (a cracked ply has >= 2 with the other ply)")
if [p["brittle"] for p in r["plies"]] != [True, False, True]: fail.append("glass plies should be outer and inner")
if not f["glass_pieces"] - f["free_glass_pieces"] >= 1: fail.append("no glass piece bonded to the interlayer")
for k in ["shape_k", "scale_lambda", "ks_distance"]: f["weibull"][k]
for k in ["exponent_b", "size_min", "ks_distance"]: f["power_law"][k]
m = r["mass_conservation"]
if not (m["conserved"] and abs(m["relative_error"]) <= 1e-9 and m["reference"] > 0): fail.append(f"mass {m}")
s = r["impact_summary"]
if not s["peak_contact_force"] > 0: fail.append("no contact force")
if not s["contact_duration"] > 0: fail.append("no contact duration")
if s["first_crack_time"][outer] is None or s["first_crack_time"][outer] < 0: fail.append("no first crack time")
for k in ["fracture", "joint_friction", "friction", "dissipated"]: s["energy"][k]
if not s["energy"]["fracture"] > 0: fail.append("no fracture energy")
frag = open(f"{d}/fragments.csv").read().splitlines()
if not frag[0].startswith("piece,ply,brittle,bonded,cells,mass,area,equivalent_diameter"): fail.append("fragments.csv header")
if len(frag) - 1 != f["pieces"]: fail.append("fragments.csv rows")
cr = open(f"{d}/cracks.csv").read().splitlines()
if not cr[0].startswith("polyline,ply,kind,class,length"): fail.append("cracks.csv header")
if len(cr) - 1 != c["polylines"]: fail.append("cracks.csv rows")
md = open(f"{d}/report.md").read()
# The pictures: each listed one exists, is a PNG of some size, and report.md shows it.
expected = {"cracks_impact_zone.png", "cracks.png", "fragment_sizes.png", "fragment_cdf.png",
            "energy.png", "ply_energy.png", "force.png", "deflection.png"}
listed = {p["file"] for p in r["pictures"]}
if listed != expected: fail.append(f"pictures {sorted(listed)} ({r['pictures_note']})")
for name in listed:
    path = f"{d}/{name}"
    if not os.path.exists(path) or open(path, "rb").read(8) != b"\x89PNG\r\n\x1a\n" or os.path.getsize(path) < 5000:
        fail.append(f"{name} is not a rendered PNG")
    if f"]({name})" not in md: fail.append(f"report.md does not show {name}")
if not s["max_back_face_deflection"] > 0: fail.append("no back-face deflection")
strain = s["energy"]["strain_per_ply"]
if sorted(strain) != sorted(p["name"] for p in r["plies"]) or not all(v["max"] > 0 for v in strain.values()):
    fail.append(f"strain energy per ply {strain}")
if not s["impactor_mass"] > 0 or not s["energy"]["absorbed"] > 0: fail.append("impactor energy")
# The joints' split (glass cracking, interface debonding, interlayer tearing) adds up to the ledger.
e = s["energy"]
split = e["glass_fracture"] + e["interface_debonding"] + e["interlayer_tearing"]
if not abs(split - e["fracture"]) <= 0.05 * e["fracture"]:
    fail.append(f"glass + interface + interlayer fracture {split} vs ledger {e['fracture']}")
if not e["glass_fracture"] > 0: fail.append("no glass fracture energy")
# Each glass ply's energy splits by mode without loss, and the figures name the same numbers.
for ply, by_mode in e["glass_fracture_by_mode_per_ply"].items():
    total = e["glass_fracture_per_ply"][ply]
    if not abs(sum(by_mode.values()) - total) <= 1e-9 * max(1.0, abs(total)):
        fail.append(f"{ply}: modes {by_mode} do not add up to {total}")
# The interlayer is stretched at least somewhere where the ball bends the plate; no element
# can be unstretched everywhere (stretch >= 1 by definition).
st = s["max_stretch_per_ply"]
if sorted(st) != sorted(p["name"] for p in r["plies"]): fail.append(f"stretch per ply {st}")
for ply, v in st.items():
    if not (v["max"] > 1.0 and v["final"] >= 1.0 and v["max"] >= v["final"]): fail.append(f"stretch of {ply}: {v}")
if not s["final_back_face_deflection"] <= s["max_back_face_deflection"]: fail.append("final deflection above the largest")
# Crack speed along connected paths, compared with the ply's Rayleigh speed (the scene is there);
# a path above c_R is a warning, never the table's speed.
ps = c["path_speed"][outer]
if not ps["measured_paths"] >= 1 or ps["fastest"] is None: fail.append(f"no crack path speed in the outer ply {ps}")
if not (ps["rayleigh_speed"] or 0) > 0: fail.append("no Rayleigh speed for the outer ply")
elif ps["above_rayleigh"]:
    if not any(w.startswith(f"{outer}:") for w in c["speed_warnings"]): fail.append("no warning for a path above c_R")
    if f"**Warning** ({outer})" not in md: fail.append("report.md does not flag the path above c_R")
if ps["fastest_below_rayleigh"] and not ps["fastest_below_rayleigh"]["speed"] <= ps["rayleigh_speed"]:
    fail.append("the speed below c_R is above it")
if "speed" in c["front"][outer]: fail.append("front speed (mixes disconnected cracks) is back")
if "(reference 22" in md: fail.append("report.md compares the 2D cone with the 3D 22-degree cone")
if c["configuration"] != "reference": fail.append("cracks not measured in the reference configuration")
if os.environ.get("POST_EXPECT_CONE") == "1":
    if not cone["found"]: fail.append("no cone")
    for side in ("left", "right"):
        if cone[side] and cone[side]["follows_mesh_lines"]: fail.append(f"{side} flank follows mesh lines")
for ply in os.environ.get("POST_CRACKED_PLIES", "").split():
    if not c["crack_length_per_ply"].get(ply, 0) > 0: fail.append(f"no cracks in {ply}")
if fail:
    print("FAIL:", "; ".join(fail), file=sys.stderr); sys.exit(1)
angles = ", ".join(f"{k} {cone[k]['angle_deg']:.1f} deg" for k in ("left", "right") if cone[k])
print(f"ok: crack length per ply {c['crack_length_per_ply']}, {f['glass_pieces']} glass pieces, "
      f"{cone['verdict']} ({angles}), deflection {s['max_back_face_deflection']:.3g} m, "
      f"peak force {s['peak_contact_force']:.4g} N/m, {len(r['pictures'])} pictures")
PY
