#!/usr/bin/env bash
# jezero pipeline on the tiny fixture: every step's folder and the index. The
# WCET step is skipped (--no-wcet: tests/wcet covers it, and its baseline
# inputs need full-length descents) and must say 'not run'.
set -euo pipefail
jezero=$1 root=$2 work=$3
cd "$root"
rm -rf "$work/pipe"
"$jezero" pipeline models/fixtures/tiny-random --out "$work/pipe" --scenario "$work/short.toml" \
  --episodes 1 --attacked-episodes 1 --calibration-episodes 1 --calibration-frames 40 --no-wcet
i=$work/pipe/index.json
test -f "$work/pipe/index.md"
jq -e '[.steps[].name] == ["codegen", "build", "verify", "wcet"]' "$i"
jq -e '[.steps[] | select(.name != "wcet") | .status] == ["pass", "pass", "pass"]' "$i"
jq -e '.steps[3].status == "not run"' "$i"
jq -e '.passed == true' "$i"
test -f "$work/pipe/codegen/report.md"
test -f "$work/pipe/build/flight.so"
jq -e '.flights | length == 4' "$work/pipe/verify/report.json"
echo "pipeline on the tiny fixture: ok"
