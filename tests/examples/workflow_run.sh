#!/usr/bin/env bash
# End-to-end `fdem run` on a tiny 2-case workflow over tests/data/small_2d.yaml (a few us of
# simulated time, seconds per case). MODE is one of:
#   rerun   run, run again (every stage skipped), change a material (mesh skipped, solve and post
#           re-run), --from post (only post), and `fdem check` on the workflow
#   failure one case's solve goes unstable and stops: the other case completes, the manifest says
#           which stage failed and why, exit code 3, and a re-run retries only the failed stage
#   resume  kill -9 `fdem run` in the middle of a solve, run again: it completes, consistently
# Usage: workflow_run.sh FDEM SMALL_SCENE OUT_DIR MODE
set -eu
fdem=$1 scene=$2 out=$3 mode=$4
rm -rf "$out"
mkdir -p "$out"
cp "$scene" "$out/small_2d.yaml"
wf="$out/workflow.yaml"
dir="$out/run"
fail() { echo "FAIL: $*" >&2; exit 1; }

# Checks DIR/comparison.{json,csv,md}: one row per case, in order, with its status; done cases
# have their figures; with PLOTS=1 the plots exist and comparison.md shows them.
check_comparison() {  # arguments: CASE=STATUS ...
  python3 - "$dir" "$@" <<'PY'
import csv, json, os, sys
d = sys.argv[1]
want = [a.rsplit("=", 1) for a in sys.argv[2:]]
c = json.load(open(f"{d}/comparison.json"))
fail = []
if [(r["name"], r["status"]) for r in c["cases"]] != [(n, s) for n, s in want]:
    fail.append(f"cases {[(r['name'], r['status']) for r in c['cases']]}, expected {want}")
keys = [m["key"] for m in c["metrics"]]
for k in ["peak_contact_force", "contact_duration", "energy_absorbed", "max_back_face_deflection",
          "glass_fragments", "free_glass_mass", "cone_angle", "wall_seconds"]:
    if k not in keys: fail.append(f"no metric {k}")
if not any(k.startswith("crack_length_") for k in keys): fail.append("no crack length per ply")
for r in c["cases"]:
    if r["status"] == "done":
        if not (r["values"]["peak_contact_force"] or 0) > 0: fail.append(f"{r['name']}: no peak force")
        if not (r["values"]["wall_seconds"] or 0) > 0: fail.append(f"{r['name']}: no wall time")
        for p, v in r["swept"].items():
            if not v["text"]: fail.append(f"{r['name']}: {p} has no value")
    elif not r["reason"]:
        fail.append(f"{r['name']}: {r['status']} without a reason")
rows = list(csv.reader(open(f"{d}/comparison.csv")))
if len(rows) != len(want) + 1 or [r[0] for r in rows[1:]] != [n for n, _ in want]:
    fail.append(f"comparison.csv rows {[r[0] for r in rows[1:]]}")
if any(len(r) != len(rows[0]) for r in rows): fail.append("comparison.csv row widths")
md = open(f"{d}/comparison.md").read()
for n, _ in want:
    if n not in md: fail.append(f"comparison.md lacks {n}")
if os.environ.get("PLOTS") == "1":
    plots = [f for f in os.listdir(d) if f.startswith("comparison_") and f.endswith(".png")]
    if "comparison_peak_contact_force.png" not in plots: fail.append(f"plots {plots}")
    for f in plots:
        if f"]({f})" not in md: fail.append(f"comparison.md does not show {f}")
if fail:
    print("FAIL:", "; ".join(fail), file=sys.stderr); sys.exit(1)
print("comparison ok:", ", ".join(f"{r['name']} {r['status']}" for r in c["cases"]))
PY
}

# Checks the manifest against the disk; extra arguments are CASE:STAGE=STATUS expectations.
check_manifest() {
  python3 - "$dir" "$@" <<'PY'
import json, os, sys
d = sys.argv[1]
m = json.load(open(f"{d}/manifest.json"))
fail = []
expect = {}
for arg in sys.argv[2:]:
    where, status = arg.rsplit("=", 1)
    case, stage = where.rsplit(":", 1)
    expect[(case, stage)] = status
names = [c["name"] for c in m["cases"]]
for (case, stage), status in expect.items():
    if case not in names: fail.append(f"no case {case} in {names}"); continue
    c = m["cases"][names.index(case)]
    got = c["stages"].get(stage, {}).get("status")
    if got != status: fail.append(f"{case} {stage}: {got}, expected {status}")
for c in m["cases"]:
    for stage, e in c["stages"].items():
        if e["status"] in ("done", "skipped"):
            if len(e.get("input_hash", "")) != 64: fail.append(f"{c['name']} {stage}: no input hash")
            if e.get("fdem_version") != m["fdem_version"]: fail.append(f"{c['name']} {stage}: version")
            if not e.get("wall_seconds", 0) > 0: fail.append(f"{c['name']} {stage}: wall time")
            for f in e["outputs"]["files"]:
                if not os.path.isfile(f"{d}/{f}"): fail.append(f"{c['name']} {stage}: {f} missing")
        if e["status"] == "failed" and not e.get("error"): fail.append(f"{c['name']} {stage}: no error")
    for entry in os.listdir(f"{d}/{c['dir']}"):
        if entry.endswith(".partial"): fail.append(f"{c['name']}: {entry} left behind")
if fail:
    print("FAIL:", "; ".join(fail), file=sys.stderr); sys.exit(1)
print("manifest ok:", ", ".join(f"{c['name']} {c['status']}" for c in m["cases"]))
PY
}

write_workflow() {  # $1: the sweep's parameter line, $2: extra override lines
  cat >"$wf" <<EOF
name: workflow test
scene: small_2d.yaml
overrides:
  solver.end_time: ${END_TIME:-5 us}
  solver.output_interval: 1 us
  impactor.gap: 0.03 mm
$2
sweep:
  parameters:
    $1
stages:
  solve: {threads: 1}
  post: {render: false}
EOF
}

run() {  # runs fdem run, keeps its messages in $log, returns its exit code in $code
  log="$out/log_$1.txt"
  shift
  set +e
  "$fdem" run "$wf" --out "$dir" "$@" >"$log" 2>&1
  code=$?
  set -e
  cat "$log"
}

case $mode in
  rerun)
    write_workflow 'materials.pvb.long_term_shear_modulus: ["0.69 MPa", "2 MPa"]' "  materials.steel.E: 200 GPa"
    a=pvb.long_term_shear_modulus=0.69MPa b=pvb.long_term_shear_modulus=2MPa
    "$fdem" check "$wf" 2>&1 | tee "$out/check.txt"
    grep -q "2 case(s)" "$out/check.txt" || fail "fdem check does not list 2 cases"
    run first --jobs 2
    [[ $code -eq 0 ]] || fail "first run exit code $code"
    grep -q "2 job(s), 1 thread(s) each" "$log" || fail "the first run did not run 2 jobs"
    check_manifest $a:mesh=done $a:solve=done $a:post=done $b:mesh=done $b:solve=done $b:post=done
    for c in $a $b; do
      [[ -s "$dir/$c/report/report.json" && -s "$dir/$c/results/frames.pvd" && -s "$dir/$c/mesh/mesh.msh" ]] ||
        fail "outputs of $c missing"
    done
    grep -q "overall: 6/6 stages finished (6 run" "$log" || fail "no overall progress line"
    PLOTS=1 check_comparison $a=done $b=done
    run second
    [[ $code -eq 0 ]] || fail "second run exit code $code"
    check_manifest $a:mesh=skipped $a:solve=skipped $a:post=skipped $b:mesh=skipped $b:solve=skipped $b:post=skipped
    grep -q "(0 run, 6 skipped, 0 failed)" "$log" || fail "the second run ran something"
    # A material change: the meshes stand, the solves and posts re-run.
    sed -i 's/materials.steel.E: 200 GPa/materials.steel.E: 250 GPa/' "$wf"
    run material
    [[ $code -eq 0 ]] || fail "material run exit code $code"
    check_manifest $a:mesh=skipped $a:solve=done $a:post=done $b:mesh=skipped $b:solve=done $b:post=done
    grep -q "E: 250 GPa" "$dir/$a/scene.yaml" || fail "the case scene does not have the new E"
    run from_post --from post
    [[ $code -eq 0 ]] || fail "--from post exit code $code"
    check_manifest $a:mesh=skipped $a:solve=skipped $a:post=done $b:mesh=skipped $b:solve=skipped $b:post=done
    ;;
  failure)
    # A forced time step 10x the stable limit: that case's solve stops early (exit 1).
    write_workflow 'solver.time_step: ["2 ns", "40 ns"]' "  solver.force_time_step: true"
    good=solver.time_step=2ns bad=solver.time_step=40ns
    run first
    [[ $code -eq 3 ]] || fail "exit code $code, expected 3"
    check_manifest $good:mesh=done $good:solve=done $good:post=done $bad:mesh=done $bad:solve=failed $bad:post=not_run
    python3 - "$dir/manifest.json" "$bad" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
c = next(c for c in m["cases"] if c["name"] == sys.argv[2])
e = c["stages"]["solve"]
assert m["status"] == "failed" and m["cases_failed"] == 1, m["status"]
assert c["status"] == "failed", c["status"]
assert e["exit_code"] == 3 and e["error"].startswith("exit code 3: scene.yaml: the run stopped early"), e
assert e["failed_outputs"].endswith("results.failed"), e
print("failed case reported:", e["error"])
PY
    [[ -s "$dir/$bad/results.failed/frames.pvd" ]] || fail "the stopped run's frames are not kept"
    [[ ! -e "$dir/$bad/results" ]] || fail "a failed solve left a results directory"
    grep -q "case $bad failed at solve: exit code 3" "$log" || fail "the failure is not reported"
    check_comparison $good=done $bad=failed
    run second
    [[ $code -eq 3 ]] || fail "second run exit code $code, expected 3"
    check_manifest $good:mesh=skipped $good:solve=skipped $good:post=skipped $bad:mesh=skipped $bad:solve=failed $bad:post=not_run
    ;;
  resume)
    END_TIME="15 us" write_workflow 'impactor.velocity: ["10 m/s", "12 m/s"]' ""
    a=impactor.velocity=10m_per_s b=impactor.velocity=12m_per_s
    log="$out/log_killed.txt"
    "$fdem" run "$wf" --out "$dir" >"$log" 2>&1 &
    pid=$!
    # Wait until the first case's solve has made progress, then kill the runner outright.
    for _ in $(seq 1 600); do
      if grep -qs '"status": "running"' "$dir/manifest.json" && grep -qs '% t = ' "$dir/$a/logs/solve.log"; then
        break
      fi
      sleep 0.05
    done
    grep -qs '% t = ' "$dir/$a/logs/solve.log" || { kill -9 $pid; fail "the solve never made progress"; }
    # A second runner on the same directory is refused while the first holds it.
    set +e
    "$fdem" run "$wf" --out "$dir" >"$out/log_second_runner.txt" 2>&1
    second=$?
    set -e
    grep -q "in use by another" "$out/log_second_runner.txt" && [[ $second -eq 2 ]] ||
      { kill -9 $pid; cat "$out/log_second_runner.txt"; fail "a second runner was not refused (exit $second)"; }
    kill -9 $pid
    wait $pid 2>/dev/null || true
    cat "$log"
    python3 - "$dir/manifest.json" "$a" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
c = next(c for c in m["cases"] if c["name"] == sys.argv[2])
assert c["stages"]["solve"]["status"] == "running", c["stages"]["solve"]
assert m["status"] == "running", m["status"]
print("killed mid-solve: the manifest says running, not done")
PY
    [[ ! -e "$dir/$a/results" ]] || fail "a killed solve left a results directory"
    sleep 0.5  # the stage process dies with its runner (PR_SET_PDEATHSIG)
    before=$(ls -la --time-style=full-iso "$dir/$a/.results.partial" 2>/dev/null | md5sum)
    sleep 1
    after=$(ls -la --time-style=full-iso "$dir/$a/.results.partial" 2>/dev/null | md5sum)
    [[ $before == "$after" ]] || fail "the killed run's solve is still writing"
    run resumed
    [[ $code -eq 0 ]] || fail "resumed run exit code $code"
    check_manifest $a:mesh=skipped $a:solve=done $a:post=done $b:solve=done $b:post=done
    python3 - "$dir/manifest.json" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
assert m["status"] == "done" and m["cases_done"] == 2, (m["status"], m["cases_done"])
PY
    grep -q '"status": "completed"' "$dir/$a/results/run.json" || fail "the resumed solve did not complete"
    ;;
  *) fail "unknown mode $mode" ;;
esac
echo "ok: workflow $mode"
