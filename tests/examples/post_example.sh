#!/usr/bin/env bash
# End-to-end `fdem post`: meshes and solves a small fracturing scene (sed edits of a scene), posts
# its results, and checks the report with check_report.sh.
# Usage: [POST_MIN_GLASS_PIECES=N] post_example.sh FDEM SCENE OUT_DIR [SED_EXPRESSION...]
set -eu
fdem=$1 scene=$2 out=$3
shift 3
# The run itself, checked as every example's is (frames, ledger within 1 %, contact, run.json).
"$(dirname "$0")/solve_example.sh" "$fdem" "$scene" "$out" 1e-2 "$@"
"$fdem" post "$out/results" --out "$out/report"
"$(dirname "$0")/check_report.sh" "$out/report"
