#!/usr/bin/env bash
# `--out` that cannot be written, for `fdem mesh`, `solve` and `post`: exit 2 naming the path and
# what is wrong, found before any work (mesh does not mesh first), nothing written, no
# REPORT.tmp-post left behind. KIND: file (--out is a regular file), under_file (a file stands
# where a parent directory must be created), unwritable (a directory that refuses new files),
# unwritable_parent (a missing directory in one that refuses new files). As root, whom permission
# bits do not stop, the unwritable directory is /sys's (sysfs refuses root too).
# Usage: reliability_out_dir.sh FDEM FIXTURE_DIR WORK_DIR STAGE KIND
set -eu
fdem=$1 fixture=$2 work=$3 stage=$4 kind=$5
. "$(dirname "$0")/reliability_common.sh"
if [[ -d $work ]]; then chmod -R u+w "$work"; fi
rm -rf "$work"
mkdir -p "$work"
if [[ $(id -u) -eq 0 ]]; then
  locked=/sys/kernel
  touch "$locked/.fdem-probe" 2>/dev/null && { rm -f "$locked/.fdem-probe"; fail "$locked is writable here"; }
else
  locked="$work/locked"
  mkdir "$locked"
  chmod 555 "$locked"
fi
case $kind in
  file) touch "$work/a_file"; target="$work/a_file" pattern="a_file: --out: is a file, not a directory" ;;
  under_file) touch "$work/a_file"; target="$work/a_file/out" pattern="a_file/out: --out: cannot be created: .*a_file is a file" ;;
  unwritable) target="$locked" pattern="$locked: --out: the directory is not writable" ;;
  unwritable_parent) target="$locked/fdem-out" pattern="$locked/fdem-out: --out: cannot be created in $locked" ;;
  *) fail "unknown kind $kind" ;;
esac
case $stage in
  mesh) cmd=("$fdem" mesh "$fixture/scene.yaml" --out "$target") ;;
  solve) cmd=("$fdem" solve "$fixture/scene.yaml" --mesh "$fixture/mesh/mesh.msh" --out "$target") ;;
  post) cmd=("$fdem" post "$fixture/results" --out "$target" --no-pictures) ;;
  *) fail "unknown stage $stage" ;;
esac
run_cmd "$stage" "${cmd[@]}"
[[ $code -eq 2 ]] || fail "exit code $code, expected 2"
grep -Eq -- "$pattern" "$log" || fail "the message does not match /$pattern/"
! grep -q "internal failure" "$log" || fail "reported as an internal failure"
! grep -Eq "meshing scene|solving scene|elements, [0-9]+ nodes" "$log" || fail "$stage worked before checking --out"
[[ -z $(ls -A "$work" | grep -v -e a_file -e locked -e "$stage.log") ]] || fail "left behind: $(ls -A "$work")"
[[ ! -e "$target.tmp-post" ]] || fail "left $target.tmp-post behind"
if [[ $kind == file || $kind == under_file ]]; then [[ -f "$work/a_file" && ! -s "$work/a_file" ]] || fail "a_file changed"; fi
if [[ $(id -u) -ne 0 ]]; then [[ -z $(ls -A "$locked") ]] || fail "wrote into $locked"; chmod 755 "$locked"; fi
echo "ok: $stage --out $kind"
