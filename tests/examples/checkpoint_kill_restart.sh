#!/usr/bin/env bash
# Acceptance of checkpoint and restart (issue 15): a fracturing solve killed with SIGKILL in the
# middle and restarted from its checkpoint ends with the same bytes as an uninterrupted run: every
# frame, frames.pvd, energy.csv, impactor.csv, cracks.vtu and cracks.pvd. The killed run solves on
# 2 threads, the reference and the restart on 1. The checkpoint must fall after facets opened and
# with contact couples alive, and facets must open after it too. Then a finished run extended
# with --restart --end-time matches a run whose scene asks for the longer end time.
# Usage: checkpoint_kill_restart.sh FDEM SCENE OUT_DIR
set -eu
fdem=$1 scene=$2 out=$3
rm -rf "$out"
mkdir -p "$out"
# small_2d fracturing (as post_e2e), a faster impactor, 16 us with a frame every microsecond.
edit() {
  sed -e "s/fracture: false/fracture: true/" -e "s/velocity: 10 m\/s/velocity: 30 m\/s/" \
    -e "s/^solver:/solver:\n  end_time: $1\n  output_interval: 1 us/" "$scene" >"$2"
}
edit "16 us" "$out/scene.yaml"
edit "20 us" "$out/scene_20us.yaml"
"$fdem" -q mesh "$out/scene.yaml" --out "$out/mesh" >/dev/null
mesh=$out/mesh/mesh.msh

"$fdem" -q solve "$out/scene.yaml" --mesh "$mesh" --out "$out/reference" --threads 1

# Killed once frames.pvd lists 10 of the 17 frames; a checkpoint every 0.2 s of wall time.
"$fdem" -q solve "$out/scene.yaml" --mesh "$mesh" --out "$out/killed" --threads 2 \
  --checkpoint-every "0.2 s" &
pid=$!
frames() { grep -c '<DataSet' "$out/killed/frames.pvd" 2>/dev/null || echo 0; }
for _ in $(seq 1 1200); do
  [[ $(frames) -ge 10 && -f "$out/killed/checkpoint.fdem" ]] && break
  kill -0 $pid 2>/dev/null || break
  sleep 0.05
done
kill -9 $pid 2>/dev/null || { echo "FAIL: the solve ended before it could be killed" >&2; exit 1; }
wait $pid 2>/dev/null || true
at_kill=$(frames)
[[ -f "$out/killed/checkpoint.fdem" ]] || { echo "FAIL: no checkpoint before the kill" >&2; exit 1; }
grep -q '"status": "running"' "$out/killed/run.json" || { echo "FAIL: run.json of the killed run" >&2; exit 1; }

"$fdem" solve "$out/scene.yaml" --mesh "$mesh" --restart "$out/killed" --threads 1 \
  >"$out/restart.log" 2>&1 || { cat "$out/restart.log"; echo "FAIL: the restart failed" >&2; exit 1; }
line=$(grep 'restarting from' "$out/restart.log")
echo "$line"
read -r step joints couples < <(echo "$line" |
  sed -n 's/.*step \([0-9]*\), [0-9]* nodes, \([0-9]*\) joints, \([0-9]*\) contact couples.*/\1 \2 \3/p')
final_steps=$(sed -n 's/.*"steps": \([0-9]*\).*/\1/p' "$out/reference/run.json")
final_joints=$(grep -o '"joints": [0-9]*' "$out/reference/run.json" | grep -o '[0-9]*$')
echo "killed at $at_kill frames; checkpoint at step $step of $final_steps with $joints facets opened and $couples couples; $final_joints facets at the end"
[[ $step -gt 0 && $step -lt $final_steps ]] || { echo "FAIL: the checkpoint is not mid-run" >&2; exit 1; }
[[ $joints -gt 0 ]] || { echo "FAIL: no facet opened before the checkpoint" >&2; exit 1; }
[[ $couples -gt 0 ]] || { echo "FAIL: no contact couples across the checkpoint" >&2; exit 1; }
[[ $final_joints -gt $joints ]] || { echo "FAIL: no facet opened after the checkpoint" >&2; exit 1; }
grep -q '"status": "completed"' "$out/killed/run.json" || { echo "FAIL: the restart did not complete" >&2; exit 1; }

same() {
  local a=$1 b=$2 what=$3
  for f in frames.pvd energy.csv impactor.csv cracks.vtu cracks.pvd \
    $(sed -n 's/.*file="\([^"]*\)".*/\1/p' "$a/frames.pvd" "$a/cracks.pvd"); do
    cmp -s "$a/$f" "$b/$f" || { echo "FAIL: $what: $f differs" >&2; exit 1; }
  done
  # Nothing of the killed run beyond what the uninterrupted one wrote.
  local extra
  extra=$(comm -13 <(ls "$a" | grep -v '^checkpoint' | sort) <(ls "$b" | grep -v '^checkpoint' | sort))
  [[ -z $extra ]] || { echo "FAIL: $what: extra files $extra" >&2; exit 1; }
}
same "$out/reference" "$out/killed" "kill -9 and restart"
echo "ok: bitwise the same as the uninterrupted run ($(grep -c '<DataSet' "$out/reference/frames.pvd") frames)"

# A finished run with checkpointing extended to 20 us against a run of 20 us.
"$fdem" -q solve "$out/scene.yaml" --mesh "$mesh" --out "$out/extended" --threads 1 \
  --checkpoint-every "10 min"
"$fdem" -q solve "$out/scene.yaml" --mesh "$mesh" --restart "$out/extended" --end-time "20 us" \
  --threads 2
"$fdem" -q solve "$out/scene_20us.yaml" --mesh "$mesh" --out "$out/long" --threads 1
same "$out/long" "$out/extended" "--end-time extension"
echo "ok: the extended run is bitwise the 20 us run"
