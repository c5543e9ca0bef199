#!/usr/bin/env bash
# `fdem run` stopped by SIGNAL (TERM or INT) in the middle of a solve: it stops the stage, writes
# the manifest with status `interrupted` (the stage failed, "interrupted"), releases its lock and
# exits 128 + the signal's number; no stage process is left.
# Usage: reliability_workflow_signal.sh FDEM SMALL_SCENE WORK_DIR SIGNAL
set -eu
fdem=$1 scene=$2 work=$3 signal=$4
. "$(dirname "$0")/reliability_common.sh"
rm -rf "$work"
mkdir -p "$work"
cp "$scene" "$work/small_2d.yaml"
wf="$work/workflow.yaml"
cat >"$wf" <<EOF2
name: interrupted
scene: small_2d.yaml
overrides:
  solver.end_time: 500 us
  solver.output_interval: 1 us
sweep:
  parameters:
    impactor.velocity: ["10 m/s", "12 m/s"]
stages:
  solve: {threads: 1}
  post: {render: false}
EOF2
dir="$work/run"
case=impactor.velocity=10m_per_s
"$fdem" run "$wf" --out "$dir" >"$work/run.log" 2>&1 &
pid=$!
for _ in $(seq 1 600); do
  [[ $(grep -cs '<DataSet' "$dir/$case/.results.partial/frames.pvd") -ge 2 ]] && break
  sleep 0.05
done
solve_pid=$(pgrep -P $pid || true)
kill "-$signal" $pid
set +e
wait $pid
code=$?
set -e
cat "$work/run.log"
number=$(kill -l "$signal")
[[ $code -eq $((128 + number)) ]] || fail "exit code $code, expected $((128 + number))"
[[ -z $solve_pid ]] || ! kill -0 "$solve_pid" 2>/dev/null || fail "the solve process $solve_pid is still running"
python3 - "$dir/manifest.json" "$case" "$number" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
c = next(c for c in m["cases"] if c["name"] == sys.argv[2])
solve = c["stages"]["solve"]
assert m["status"] == "interrupted", m["status"]
assert solve["status"] == "failed" and solve["error"] == f"interrupted (signal {sys.argv[3]})", solve
assert solve["exit_code"] == 128 + int(sys.argv[3]), solve
print("manifest:", m["status"], "; solve:", solve["error"])
PY
flock -n "$dir/.fdem-run.lock" true || fail "the lock is still held"
echo "ok: fdem run stopped by SIG$signal"
