#!/usr/bin/env bash
# `fdem run` resumes a case's solve from its checkpoint: the runner is killed (SIGKILL, its solve
# dies with it) once the fracturing solve has written a checkpoint, and the next `fdem run`
# restarts that solve with --restart instead of solving from t = 0 (the log and the manifest's
# `resumed_from` say so); its results are bitwise those of an uninterrupted workflow. A checkpoint
# that cannot be used (here a damaged one) is not resumed from: the solve is redone, with the
# same results.
# Usage: checkpoint_workflow_resume.sh FDEM SMALL_SCENE OUT_DIR
set -eu
fdem=$1 scene=$2 out=$3
rm -rf "$out"
mkdir -p "$out"
cp "$scene" "$out/small_2d.yaml"
fail() { echo "FAIL: $*" >&2; exit 1; }
cat >"$out/workflow.yaml" <<EOF
name: checkpoint resume
scene: small_2d.yaml
overrides:
  solver.fracture: true
  solver.end_time: 16 us
  solver.output_interval: 1 us
sweep:
  parameters:
    impactor.velocity: ["30 m/s"]
stages:
  solve: {threads: 1}
  post: {render: false}
EOF
case=impactor.velocity=30m_per_s

"$fdem" run "$out/workflow.yaml" --out "$out/reference" >"$out/log_reference.txt" 2>&1 ||
  { cat "$out/log_reference.txt"; fail "the reference workflow failed"; }

# Runs the workflow into $out/run and kills the runner once its solve checkpointed past a third.
run_and_kill() {
  "$fdem" run "$out/workflow.yaml" --out "$out/run" --checkpoint-every "0.2 s" >"$out/log_$1.txt" 2>&1 &
  local pid=$!
  local partial="$out/run/$case/.results.partial"
  for _ in $(seq 1 1200); do
    if [[ -f "$partial/checkpoint.fdem" ]] &&
      [[ $(grep -c '<DataSet' "$partial/frames.pvd" 2>/dev/null || echo 0) -ge 7 ]]; then
      break
    fi
    kill -0 $pid 2>/dev/null || break
    sleep 0.05
  done
  kill -9 $pid 2>/dev/null || fail "the workflow ended before it could be killed"
  wait $pid 2>/dev/null || true
  # The stage process dies with its runner (PR_SET_PDEATHSIG); wait until it has.
  for _ in $(seq 1 100); do
    pgrep -f "solve scene.yaml --mesh mesh/mesh.msh --out .results.partial" >/dev/null || break
    sleep 0.05
  done
  [[ -f "$partial/checkpoint.fdem" ]] || fail "no checkpoint in $partial"
}

same_results() {
  local a="$out/reference/$case/results" b="$out/run/$case/results"
  for f in frames.pvd energy.csv impactor.csv cracks.vtu cracks.pvd \
    $(sed -n 's/.*file="\([^"]*\)".*/\1/p' "$a/frames.pvd"); do
    cmp -s "$a/$f" "$b/$f" || fail "$1: $f differs from the uninterrupted workflow's"
  done
}

run_and_kill killed
"$fdem" run "$out/workflow.yaml" --out "$out/run" --checkpoint-every "0.2 s" >"$out/log_resumed.txt" 2>&1 ||
  { cat "$out/log_resumed.txt"; fail "the resumed workflow failed"; }
grep 'resuming from its checkpoint' "$out/log_resumed.txt" || { cat "$out/log_resumed.txt"; fail "the solve was not resumed"; }
grep -q 'restarting from' "$out/run/$case/logs/solve.log" || fail "the solve log shows no restart"
python3 - "$out/run/manifest.json" "$case" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
c = next(c for c in m["cases"] if c["name"] == sys.argv[2])
s = c["stages"]["solve"]
assert s["status"] == "done", s
assert s["resumed_from"]["steps"] > 0 and s["resumed_from"]["time"] > 0, s
assert c["stages"]["post"]["status"] == "done", c["stages"]["post"]
assert m["status"] == "done", m["status"]
print("resumed from t =", s["resumed_from"]["time"], "step", s["resumed_from"]["steps"])
PY
same_results "resumed"
echo "ok: the resumed solve is bitwise the uninterrupted one"

# A damaged checkpoint: the solve is redone from t = 0, with the same results.
rm -rf "$out/run"
run_and_kill killed_again
printf 'damaged' | dd of="$out/run/$case/.results.partial/checkpoint.fdem" bs=1 seek=100 conv=notrunc status=none
"$fdem" run "$out/workflow.yaml" --out "$out/run" >"$out/log_redone.txt" 2>&1 ||
  { cat "$out/log_redone.txt"; fail "the redone workflow failed"; }
grep -q 'cannot be used.*solving again' "$out/log_redone.txt" || { cat "$out/log_redone.txt"; fail "no word of the unusable checkpoint"; }
! grep -q 'restarting from' "$out/run/$case/logs/solve.log" || fail "the solve restarted from a damaged checkpoint"
python3 - "$out/run/manifest.json" "$case" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
c = next(c for c in m["cases"] if c["name"] == sys.argv[2])
assert "resumed_from" not in c["stages"]["solve"], c["stages"]["solve"]
assert c["stages"]["solve"]["status"] == "done"
PY
same_results "redone"
echo "ok: a damaged checkpoint is not resumed from; the redone solve is the same"
