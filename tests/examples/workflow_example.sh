#!/usr/bin/env bash
# A workflow example at a small size: copies the workflow and the scenes beside it into OUT_DIR,
# edits the workflow copy (sed expressions: a coarser mesh, a shorter run, fewer cases), runs
# `fdem run` on it, and checks that every case ran every stage, each report exists and the
# comparison lists every case. With RERUN=1 it runs again and checks that every stage is skipped.
# Usage: [RERUN=1] workflow_example.sh FDEM WORKFLOW OUT_DIR [SED_EXPRESSION...]
set -eu
fdem=$1 workflow=$2 out=$3
shift 3
rm -rf "$out"
mkdir -p "$out"
cp "$(dirname "$workflow")"/*.yaml "$out/"
copy="$out/$(basename "$workflow")"
for expression in "$@"; do
  sed -i "$expression" "$copy"
done
"$fdem" run "$copy" --out "$out/run"
python3 - "$out/run" <<'PY'
import json, os, sys
d = sys.argv[1]
m = json.load(open(f"{d}/manifest.json"))
fail = []
if m["status"] != "done": fail.append(f"status {m['status']}")
for c in m["cases"]:
    for stage in ("mesh", "solve", "post"):
        status = c["stages"].get(stage, {}).get("status")
        if status not in ("done", "skipped"): fail.append(f"{c['name']} {stage}: {status}")
    report = f"{d}/{c['dir']}/report/report.json"
    if not os.path.isfile(report): fail.append(f"{c['name']}: no report.json")
comparison = json.load(open(f"{d}/comparison.json"))
if [r["name"] for r in comparison["cases"]] != [c["name"] for c in m["cases"]]:
    fail.append("comparison.json does not list every case")
if any(r["status"] != "done" for r in comparison["cases"]): fail.append("a case without a report")
if fail:
    print("FAIL:", "; ".join(fail), file=sys.stderr); sys.exit(1)
print(f"ok: {len(m['cases'])} case(s):", ", ".join(
    f"{r['name']} peak force {r['values']['peak_contact_force']:.4g} N/m" for r in comparison["cases"]))
PY
if [[ ${RERUN:-0} == 1 ]]; then
  log="$out/rerun.log"
  "$fdem" run "$copy" --out "$out/run" 2>&1 | tee "$log"
  grep -Eq "\(0 run, [0-9]+ skipped, 0 failed\)" "$log" || { echo "FAIL: the second run ran stages" >&2; exit 1; }
fi
