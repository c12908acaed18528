#!/usr/bin/env bash
# A criterion that cannot be met: nonzero exit, and the message and report
# name the failed criterion.
set -euo pipefail
jezero=$1 root=$2 work=$3
read -r -a common < "$work/common_args"
cd "$root"
rm -rf "$work/fail" && cp -r "$work/one" "$work/fail"  # resumes its flights
set +e
"$jezero" verify "${common[@]}" --out "$work/fail" --min-detector-agreement 1.5 > "$work/fail.log" 2>&1
status=$?
set -e
cat "$work/fail.log"
test "$status" -ne 0
grep -q 'verification FAILED: detector_agreement_clean, detector_agreement_attacked' "$work/fail.log"
grep -q '\*\*FAIL\*\*: failed `detector_agreement_clean` `detector_agreement_attacked`' "$work/fail/report.md"
jq -e '.passed == false' "$work/fail/report.json"
echo "failing criterion reported"
