#!/usr/bin/env bash
# Rewrites the generated key reference in docs/input.md from `fdem check --print-schema`.
set -eu
fdem=$1 doc=$2
ref=$(mktemp)
"$fdem" check --print-schema > "$ref"
awk -v ref="$ref" '
  /<!-- BEGIN GENERATED KEY REFERENCE -->/ { print; while ((getline line < ref) > 0) print line; skip = 1; next }
  /<!-- END GENERATED KEY REFERENCE -->/ { skip = 0 }
  !skip { print }' "$doc" > "$doc.new"
mv "$doc.new" "$doc"
