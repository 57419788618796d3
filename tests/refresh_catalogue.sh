#!/bin/sh
# Put the catalogue of tests/test_badinput.c into docs/error-catalogue.md (the
# table under "## Files and values"); test_badinput's doc_matches checks it.
# Usage: sh tests/refresh_catalogue.sh [BUILD_DIR]   (default build)
set -eu
B=${1:-build}
make --no-print-directory B="$B" "$B/tests/test_badinput" >/dev/null
doc=docs/error-catalogue.md
tmp=$(mktemp "$doc.XXXXXX")
"$B/tests/test_badinput" --markdown > "$tmp.table"
awk -v table="$tmp.table" '
  /^\| case \| input \| command \| exit \| message \|$/ { while ((getline l < table) > 0) print l; skip = 1; next }
  skip && /^\|/ { next }
  { skip = 0; print }
' "$doc" > "$tmp"
rm -f "$tmp.table"
mv "$tmp" "$doc"
