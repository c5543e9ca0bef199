#!/usr/bin/env bash
# Runs one fdem command line and checks its exit code, a pattern in its messages and, for bad
# input, that nothing was written to the output directory.
# Usage: cli_case.sh EXPECTED_EXIT PATTERN OUT_DIR -- COMMAND...
set -u
expected=$1 pattern=$2 out=$3
shift 4
rm -rf "$out"
log=$(mktemp)
"$@" >"$log" 2>&1
code=$?
cat "$log"
status=0
if [[ $code -ne $expected ]]; then
  echo "FAIL: exit code $code, expected $expected" >&2
  status=1
fi
if [[ -n "$pattern" ]] && ! grep -Eq -- "$pattern" "$log"; then
  echo "FAIL: the output does not match /$pattern/" >&2
  status=1
fi
if [[ $expected -eq 2 && -e "$out" && -n "$(ls -A "$out" 2>/dev/null)" ]]; then
  echo "FAIL: bad input left files in $out: $(ls -A "$out")" >&2
  status=1
fi
rm -f "$log"
exit $status
