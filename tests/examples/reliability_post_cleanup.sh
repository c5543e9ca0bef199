#!/usr/bin/env bash
# `fdem post` that fails after it began writing (REPORT_DIR exists and holds a directory where
# report.json must go) removes its staging directory REPORT_DIR.tmp-post, and leaves REPORT_DIR
# as it was.
# Usage: reliability_post_cleanup.sh FDEM FIXTURE_DIR WORK_DIR
set -eu
fdem=$1 fixture=$2 work=$3
. "$(dirname "$0")/reliability_common.sh"
rm -rf "$work"
mkdir -p "$work/report/report.json"
touch "$work/report/report.json/keep"
run_cmd post "$fdem" post "$fixture/results" --out "$work/report" --no-pictures
[[ $code -ne 0 ]] || fail "post succeeded onto a directory named report.json"
grep -q "report.json" "$log" || fail "the message does not name report.json"
[[ ! -e "$work/report.tmp-post" ]] || fail "left report.tmp-post behind: $(ls -A "$work/report.tmp-post")"
[[ $(ls -A "$work/report") == report.json && -f "$work/report/report.json/keep" ]] ||
  fail "REPORT_DIR changed: $(ls -A "$work/report")"
echo "ok: a failed post leaves no staging directory"
