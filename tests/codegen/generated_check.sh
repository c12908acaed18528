#!/usr/bin/env bash
# The committed flight code must be exactly what `jezero codegen` makes of
# the shipped bundle: regenerate in memory and fail on any byte difference
# (docs/codegen.md, "generated/"). Exits 77 (CTest: skipped) while the
# bundle is not in the tree yet. Extra arguments go to jezero codegen.
set -euo pipefail
jezero=$1 root=$2 bundle=$3 out=$4
shift 4
cd "$root"
if [ ! -f "$bundle/manifest.json" ]; then
  echo "no $bundle/manifest.json: nothing to check yet"
  exit 77
fi
"$jezero" codegen "$bundle" --out "$out" --check "$@"
