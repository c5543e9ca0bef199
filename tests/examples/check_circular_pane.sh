#!/usr/bin/env bash
# Checks a solved circular pane on a ring support (examples/circular_pane_3d.yaml at a small
# size): the nodes of the support ring (bottom face, radius RING within a tolerance) never moved
# vertically in any frame, and the back face under the impact moved down (the pane bends) by more
# than MIN_DEFLECTION metres in the last frame, while the ring held.
# Reads the frames' .vtu files (VTK XML, zlib-compressed appended data) without VTK.
# Usage: check_circular_pane.sh RESULTS_DIR RING MIN_DEFLECTION
set -eu
results=$1 ring=$2 min_deflection=$3
python3 - "$results" "$ring" "$min_deflection" <<'PY'
import re, struct, sys, zlib

results, ring, min_deflection = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])

def read_arrays(path, names):
    data = open(path, "rb").read()
    head_end = data.index(b"<AppendedData")
    head = data[:head_end].decode()
    if 'header_type="UInt32"' not in head or "vtkZLibDataCompressor" not in head:
        sys.exit(f"FAIL: {path}: not UInt32-headed zlib appended data")
    start = data.index(b"_", head_end) + 1
    arrays = {}
    for tag in re.finditer(r"<DataArray ([^>]*)>", head):
        attrs = dict(re.findall(r'(\w+)="([^"]*)"', tag.group(1)))
        if attrs.get("Name") not in names:
            continue
        at = start + int(attrs["offset"])
        blocks = struct.unpack_from("<I", data, at)[0]
        sizes = struct.unpack_from(f"<{3 + blocks}I", data, at)[3:]
        at += 4 * (3 + blocks)
        raw = b""
        for size in sizes:
            raw += zlib.decompress(data[at:at + size])
            at += size
        if attrs["type"] != "Float64":
            sys.exit(f"FAIL: {path}: {attrs['Name']} is {attrs['type']}, not Float64")
        arrays[attrs["Name"]] = struct.unpack(f"<{len(raw) // 8}d", raw)
    missing = [n for n in names if n not in arrays]
    if missing:
        sys.exit(f"FAIL: {path}: no {', '.join(missing)}")
    return arrays

pvd = open(f"{results}/frames.pvd").read()
frames = re.findall(r'file="([^"]+)"', pvd)
if len(frames) < 2:
    sys.exit(f"FAIL: {len(frames)} frames")
tolerance = 1e-6  # m: the mesher's entity tolerance is 1e-6 m for mm-sized panes
ring_nodes, worst_ring, centre = None, 0.0, None
for name in frames:
    a = read_arrays(f"{results}/{name}", ["Points", "displacement"])
    x, u = a["Points"], a["displacement"]
    n = len(x) // 3
    reference = [(x[3 * i] - u[3 * i], x[3 * i + 1] - u[3 * i + 1], x[3 * i + 2] - u[3 * i + 2])
                 for i in range(n)]
    if ring_nodes is None:
        ring_nodes = [i for i, p in enumerate(reference)
                      if abs(p[2]) < tolerance and abs((p[0] ** 2 + p[1] ** 2) ** 0.5 - ring) < tolerance]
        bottom = [i for i, p in enumerate(reference) if abs(p[2]) < tolerance]
        if not ring_nodes:
            sys.exit(f"FAIL: no bottom-face node at radius {ring} m")
        centre = min(bottom, key=lambda i: reference[i][0] ** 2 + reference[i][1] ** 2)
    worst_ring = max([worst_ring] + [abs(u[3 * i + 2]) for i in ring_nodes])
deflection = -u[3 * centre + 2]
fail = []
if worst_ring != 0.0:
    fail.append(f"the ring moved vertically by {worst_ring:.3g} m")
if not deflection > min_deflection:
    fail.append(f"back-face deflection under the impact {deflection:.3g} m <= {min_deflection:g} m")
if fail:
    sys.exit("FAIL: " + "; ".join(fail))
print(f"ok: {len(frames)} frames, {len(ring_nodes)} ring nodes held (|u_z| = 0), "
      f"back-face deflection under the impact {deflection:.3g} m")
PY
