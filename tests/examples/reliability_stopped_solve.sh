#!/usr/bin/env bash
# A solve that stops early (tests/data/unstable_forced_dt.yaml: a forced time step above the
# stable limit) exits 3 and says `stopped` in run.json; `fdem post` reports on its frames but
# warns, on the terminal, in report.json (`solve`, `warnings`) and in report.md. A completed run's
# report has no such warning.
# Usage: reliability_stopped_solve.sh FDEM UNSTABLE_SCENE FIXTURE_DIR WORK_DIR
set -eu
fdem=$1 scene=$2 fixture=$3 work=$4
. "$(dirname "$0")/reliability_common.sh"
rm -rf "$work"
mkdir -p "$work"
run_cmd solve "$fdem" solve "$scene" --mesh "$fixture/mesh/mesh.msh" --out "$work/results" --threads 1
[[ $code -eq 3 ]] || fail "solve exit code $code, expected 3 (the run stopped early)"
grep -q "the run stopped early" "$log" || fail "solve does not say it stopped early"
grep -q '"status": "stopped"' "$work/results/run.json" || fail "run.json does not say stopped"
run_cmd post "$fdem" post "$work/results" --out "$work/report" --no-pictures
[[ $code -eq 0 ]] || fail "post exit code $code, expected 0"
grep -q "warning: post: the solve did not complete (run.json status \`stopped\`" "$log" ||
  fail "post does not warn that the solve stopped"
grep -q '^\*\*Warning\*\*: the solve did not complete' "$work/report/report.md" ||
  fail "report.md does not say the solve stopped"
run_cmd post_completed "$fdem" post "$fixture/results" --out "$work/report_completed" --no-pictures
[[ $code -eq 0 ]] || fail "post of the completed run: exit code $code"
python3 - "$work/report/report.json" "$work/report_completed/report.json" <<'PY'
import json, sys
stopped, completed = (json.load(open(p)) for p in sys.argv[1:3])
assert stopped["solve"]["status"] == "stopped" and stopped["solve"]["stop_reason"], stopped["solve"]
assert len(stopped["warnings"]) == 1 and "did not complete" in stopped["warnings"][0], stopped["warnings"]
assert completed["solve"] == {"status": "completed", "stop_reason": ""}, completed["solve"]
assert completed["warnings"] == [], completed["warnings"]
print("report of a stopped run:", stopped["warnings"][0][:80], "...")
PY
! grep -q "Warning" "$work/report_completed/report.md" || fail "a completed run's report warns"
echo "ok: a stopped solve exits 3 and its report says so"
