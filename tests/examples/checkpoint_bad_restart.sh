#!/usr/bin/env bash
# Bad restarts are bad input: exit 2 with a message naming the cause, and the results folder left
# as it was (every file's bytes compared): no checkpoint there, a corrupt or truncated one, one of
# another scene or mesh, of another format, an --end-time before the checkpoint, and the flags'
# own mistakes (--end-time without --restart, a --checkpoint-every that is not a duration).
# Usage: checkpoint_bad_restart.sh FDEM SCENE OUT_DIR
set -eu
fdem=$1 scene=$2 out=$3
rm -rf "$out"
mkdir -p "$out"
sed -e "s/^solver:/solver:\n  end_time: 2 us\n  output_interval: 1 us/" "$scene" >"$out/scene.yaml"
sed -e "s/velocity: 10 m\/s/velocity: 11 m\/s/" "$out/scene.yaml" >"$out/other_scene.yaml"
"$fdem" -q mesh "$out/scene.yaml" --out "$out/mesh" >/dev/null 2>&1
mesh=$out/mesh/mesh.msh
cp "$mesh" "$out/other_mesh.msh"
echo "// another mesh file" >>"$out/other_mesh.msh"
"$fdem" -q solve "$out/scene.yaml" --mesh "$mesh" --out "$out/run" --checkpoint-every "10 min"
[[ -f "$out/run/checkpoint.fdem" ]] || { echo "FAIL: a finished run left no checkpoint" >&2; exit 1; }
cp -r "$out/run" "$out/pristine"

failures=0
# expect_refusal NAME PATTERN DIR -- COMMAND...: exit 2, PATTERN in the messages, DIR unchanged.
expect_refusal() {
  local name=$1 pattern=$2 dir=$3
  shift 4
  local before after code=0
  before=$(cd "$dir" 2>/dev/null && find . -type f -exec sha256sum {} + | sort || true)
  "$@" >"$out/$name.log" 2>&1 || code=$?
  after=$(cd "$dir" 2>/dev/null && find . -type f -exec sha256sum {} + | sort || true)
  if [[ $code -ne 2 ]]; then
    echo "FAIL $name: exit code $code, expected 2" >&2
    failures=$((failures + 1))
  elif ! grep -Eq -- "$pattern" "$out/$name.log"; then
    echo "FAIL $name: the messages do not match /$pattern/:" >&2
    cat "$out/$name.log" >&2
    failures=$((failures + 1))
  elif [[ "$before" != "$after" ]]; then
    echo "FAIL $name: the results folder changed" >&2
    failures=$((failures + 1))
  else
    echo "ok $name: $(grep -m1 error "$out/$name.log")"
  fi
}
restart() { "$fdem" solve "$1" --mesh "$2" --restart "$3" "${@:4}"; }

mkdir -p "$out/empty"
expect_refusal no_checkpoint "no checkpoint there" "$out/empty" -- \
  restart "$out/scene.yaml" "$mesh" "$out/empty"
expect_refusal no_folder "not a results folder" "$out/run" -- \
  restart "$out/scene.yaml" "$mesh" "$out/missing"
expect_refusal other_scene "another scene" "$out/run" -- \
  restart "$out/other_scene.yaml" "$mesh" "$out/run"
expect_refusal other_mesh "another mesh" "$out/run" -- \
  restart "$out/scene.yaml" "$out/other_mesh.msh" "$out/run"
expect_refusal shorter_end_time "cannot shorten" "$out/run" -- \
  restart "$out/scene.yaml" "$mesh" "$out/run" --end-time "1 us"
expect_refusal end_time_without_restart "--end-time.*--restart" "$out/new" -- \
  "$fdem" solve "$out/scene.yaml" --mesh "$mesh" --out "$out/new" --end-time "4 us"
expect_refusal checkpoint_every_length "--checkpoint-every.*10 m" "$out/new" -- \
  "$fdem" solve "$out/scene.yaml" --mesh "$mesh" --out "$out/new" --checkpoint-every "10 m"
expect_refusal checkpoint_every_zero "--checkpoint-every" "$out/new" -- \
  "$fdem" solve "$out/scene.yaml" --mesh "$mesh" --out "$out/new" --checkpoint-every "0 s"
expect_refusal out_not_restart "is not the --restart folder" "$out/run" -- \
  restart "$out/scene.yaml" "$mesh" "$out/run" --out "$out/elsewhere"

ckpt=$out/run/checkpoint.fdem
size=$(stat -c %s "$ckpt")
printf '\x55' | dd of="$ckpt" bs=1 seek=$((size / 2)) conv=notrunc status=none
expect_refusal corrupt "corrupt" "$out/run" -- restart "$out/scene.yaml" "$mesh" "$out/run"
head -c $((size / 3)) "$out/pristine/checkpoint.fdem" >"$ckpt"
expect_refusal truncated "corrupt" "$out/run" -- restart "$out/scene.yaml" "$mesh" "$out/run"
cp "$out/pristine/checkpoint.fdem" "$ckpt"
printf '\x07' | dd of="$ckpt" bs=1 seek=8 conv=notrunc status=none
expect_refusal other_format "format 7" "$out/run" -- restart "$out/scene.yaml" "$mesh" "$out/run"
echo "not a checkpoint" >"$ckpt"
expect_refusal not_a_checkpoint "not an fdem checkpoint" "$out/run" -- \
  restart "$out/scene.yaml" "$mesh" "$out/run"

# The good checkpoint restarts the finished run (nothing to step) and leaves it complete.
cp "$out/pristine/checkpoint.fdem" "$ckpt"
"$fdem" -q solve "$out/scene.yaml" --mesh "$mesh" --restart "$out/run"
grep -q '"status": "completed"' "$out/run/run.json" || { echo "FAIL: restart of a finished run" >&2; exit 1; }
cmp -s "$out/run/energy.csv" "$out/pristine/energy.csv" || { echo "FAIL: energy.csv changed" >&2; exit 1; }
[[ $failures -eq 0 ]] || exit 1
echo "ok: every bad restart refused with exit 2, nothing changed"
