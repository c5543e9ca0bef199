# The opening that check_report.sh and check_report3d.sh share, sourced by both: the report folder
# from the script's one argument ($report), the four files every `fdem post` report writes there,
# each present and not empty, and report_json_checks, which runs the Python on its stdin after a
# preamble that gives it d (the folder), r (report.json, loaded) and fail (an empty list).
set -eu
if [[ $# -ne 1 ]]; then
  echo "usage: $(basename "$0") REPORT_DIR" >&2
  exit 2
fi
report=$1
for f in report.json report.md fragments.csv cracks.csv; do
  [[ -s "$report/$f" ]] || { echo "FAIL: $f missing" >&2; exit 1; }
done

report_json_checks() {
  {
    cat <<'PY'
import json, os, sys
d = sys.argv[1]
r = json.load(open(f"{d}/report.json"))
fail = []
PY
    cat
  } | python3 - "$report"
}
