#!/usr/bin/env bash
# generated_check.sh on a copy of the tiny fixture in a temp folder: passes on
# freshly generated code, fails on one changed byte, on an extra file, on a
# missing file and on a changed bundle, and skips (77) without a bundle.
set -euo pipefail
jezero=$1 root=$2 work=$3
check="$root/tests/codegen/generated_check.sh"
args=(--calibration synthetic --frames 8 --seed 3)
rm -rf "$work" && mkdir -p "$work"
cp -r "$root/models/fixtures/tiny-random" "$work/bundle"
regenerate() { rm -rf "$work/generated" && "$jezero" codegen "$work/bundle" --out "$work/generated" "${args[@]}" >/dev/null; }
must_fail() {
  if bash "$check" "$jezero" "$work" bundle generated "${args[@]}"; then
    echo "FAIL: the check passed with $1" && exit 1
  fi
  echo "ok: the check fails with $1"
}
regenerate
bash "$check" "$jezero" "$work" bundle generated "${args[@]}"
echo "ok: the check passes on freshly generated code"
sed -i '$ s/$/ /' "$work/generated/jezero_flight.cpp"
must_fail "one byte changed"
regenerate && echo "// stray" > "$work/generated/notes.txt"
must_fail "an extra file"
regenerate && rm "$work/generated/jezero_tables.cpp"
must_fail "a missing file"
regenerate && sed -i 's/"alarm_average_weight": 1.0/"alarm_average_weight": 0.5/' "$work/bundle/manifest.json"
# Only the manifest changed (its hash is in every banner): still a valid bundle.
must_fail "a changed bundle"
set +e
bash "$check" "$jezero" "$work" no-such-bundle generated "${args[@]}"
rc=$?
set -e
[ "$rc" -eq 77 ] || { echo "FAIL: no bundle gave $rc, expected 77 (skipped)"; exit 1; }
echo "ok: skipped without a bundle"
