#!/usr/bin/env bash
# docs/input.md carries the key reference that `fdem check --print-schema` prints, between two
# markers; this fails when the two differ, so the docs cannot drift from the code.
set -eu
fdem=$1 doc=$2
expected=$(mktemp) actual=$(mktemp)
"$fdem" check --print-schema > "$expected"
sed -n '/<!-- BEGIN GENERATED KEY REFERENCE -->/,/<!-- END GENERATED KEY REFERENCE -->/p' "$doc" \
  | sed '1d;$d' > "$actual"
if ! diff -u "$expected" "$actual"; then
  echo "FAIL: docs/input.md's key reference is out of date; regenerate it with" >&2
  echo "  tests/examples/update_schema_docs.sh build/bin/fdem docs/input.md" >&2
  exit 1
fi
echo "docs/input.md key reference is current"
