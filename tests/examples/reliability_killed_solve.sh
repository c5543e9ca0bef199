#!/usr/bin/env bash
# A solve killed mid-way (SIGNAL: KILL or TERM) leaves frames and a run.json that says `running`,
# and `fdem post` refuses the folder (exit 2, "the solve did not finish", nothing written); with
# run.json gone altogether too ("no run.json").
# Usage: reliability_killed_solve.sh FDEM FIXTURE_DIR WORK_DIR SIGNAL
set -eu
fdem=$1 fixture=$2 work=$3 signal=$4
. "$(dirname "$0")/reliability_common.sh"
rm -rf "$work"
mkdir -p "$work"
# Long enough never to finish before the kill (a frame every us, about 0.1 s each).
sed 's/end_time: 2 us/end_time: 500 us/' "$fixture/scene.yaml" >"$work/scene.yaml"
results="$work/results"
"$fdem" solve "$work/scene.yaml" --mesh "$fixture/mesh/mesh.msh" --out "$results" --threads 1 \
  >"$work/solve.log" 2>&1 &
pid=$!
for _ in $(seq 1 600); do
  [[ $(grep -cs '<DataSet' "$results/frames.pvd") -ge 3 ]] && break
  sleep 0.05
done
kill "-$signal" $pid
set +e
wait $pid
solve_code=$?
set -e
cat "$work/solve.log"
[[ $(grep -cs '<DataSet' "$results/frames.pvd") -ge 3 ]] || fail "the solve wrote no 3 frames in 30 s"
[[ $solve_code -ne 0 ]] || fail "the solve finished before it was killed"
[[ -f "$results/run.json" ]] || fail "no run.json: a killed run should leave the one it started with"
python3 - "$results/run.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert r["status"] == "running", r["status"]
assert r["scene"]["sha256"] and r["mesh"]["sha256"], r
print("killed solve: run.json says", r["status"])
PY
post() {  # $1: the report directory's name
  run_cmd "post_$1" "$fdem" post "$results" --out "$work/$1" --no-pictures
  [[ $code -eq 2 ]] || fail "post exit code $code, expected 2"
  grep -q "the solve did not finish" "$log" || fail "post does not say the solve did not finish"
  [[ ! -e "$work/$1" && ! -e "$work/$1.tmp-post" ]] || fail "post wrote $(ls "$work")"
}
post report
grep -q 'run.json: says status `running`' "$log" || fail "post does not name run.json's status"
rm "$results/run.json"
post report_no_run_json
grep -q "no run.json" "$log" || fail "post does not say run.json is missing"
echo "ok: a solve killed by SIG$signal is not reported on"
