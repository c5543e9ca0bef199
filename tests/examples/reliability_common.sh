# Shared by the reliability_*.sh cases (sourced): a short copy of tests/data/small_2d.yaml, and
# checks that fail the case with a message.
fail() { echo "FAIL: $*" >&2; exit 1; }
# short_scene SCENE END_TIME OUT_FILE [SED_EXPR...]: small_2d solved to END_TIME, a frame per us.
short_scene() {
  local scene=$1 end=$2 file=$3
  shift 3
  local edits=(-e "s/^solver:/solver:\n  end_time: $end\n  output_interval: 1 us/")
  for e in "$@"; do edits+=(-e "$e"); done
  sed "${edits[@]}" "$scene" >"$file"
}
# run_cmd NAME CMD...: runs CMD with its messages in $work/NAME.log (shown), exit code in $code.
run_cmd() {
  local name=$1
  shift
  log="$work/$name.log"
  set +e
  "$@" >"$log" 2>&1
  code=$?
  set -e
  cat "$log"
}
