#!/usr/bin/env bash
# `fdem run`: when a stage fails, the later stages' outputs made before go too. A case run to its
# report, then re-run with a forced time step that makes its solve stop early (exit 3): the solve
# is a failed case in the manifest (exit code 3, "stopped early"), its frames are kept in
# results.failed/, and the old report/ (of results that are gone) is removed, post `not_run`.
# Usage: reliability_workflow_stale.sh FDEM SMALL_SCENE WORK_DIR
set -eu
fdem=$1 scene=$2 work=$3
. "$(dirname "$0")/reliability_common.sh"
rm -rf "$work"
mkdir -p "$work"
cp "$scene" "$work/small_2d.yaml"
wf="$work/workflow.yaml"
write_workflow() {  # $1: extra override lines
  cat >"$wf" <<EOF2
name: stale outputs
scene: small_2d.yaml
overrides:
  solver.end_time: 2 us
  solver.output_interval: 1 us
$1
sweep:
  parameters:
    impactor.velocity: ["10 m/s"]
stages:
  solve: {threads: 1}
  post: {render: false}
EOF2
}
case=impactor.velocity=10m_per_s
dir="$work/run"
write_workflow ""
run_cmd first "$fdem" run "$wf" --out "$dir"
[[ $code -eq 0 ]] || fail "first run exit code $code"
[[ -f "$dir/$case/report/report.json" ]] || fail "the first run wrote no report"
write_workflow "  solver.time_step: 40 ns
  solver.force_time_step: true"
run_cmd second "$fdem" run "$wf" --out "$dir"
[[ $code -eq 3 ]] || fail "second run exit code $code, expected 3 (a case failed)"
[[ -f "$dir/$case/results.failed/frames.pvd" ]] || fail "the stopped solve's frames are not kept"
[[ ! -e "$dir/$case/results" ]] || fail "results/ of the earlier solve left in place"
[[ ! -e "$dir/$case/report" ]] || fail "report/ of the earlier results left next to results.failed/"
python3 - "$dir/manifest.json" "$case" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
c = next(c for c in m["cases"] if c["name"] == sys.argv[2])
solve, post = c["stages"]["solve"], c["stages"]["post"]
assert m["status"] == "failed" and c["status"] == "failed", (m["status"], c["status"])
assert solve["status"] == "failed" and solve["exit_code"] == 3, solve
assert "the run stopped early" in solve["error"] and solve["error"].startswith("exit code 3"), solve
assert post["status"] == "not_run" and "removed" in post["error"], post
print("failed solve:", solve["error"][:70], "...; post:", post["status"])
PY
echo "ok: a failed stage leaves no outputs of the later stages"
