#!/usr/bin/env bash
# jezero verify end to end on the tiny fixture: a scenario with 6 s episodes
# (so that the untrained agents end quickly), 2 clean + 2 attacked initial
# states, each flown by both pilots; the report must exist, name its
# criteria and count every step of every flight.
set -euo pipefail
jezero=$1 root=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
# The shipped scenario with short episodes; the atmosphere table by absolute path.
sed -e 's/^max_time_s = .*/max_time_s = 6.0/' \
    -e "s#^table = \"../data/#table = \"$root/data/#" \
    "$root/configs/jezero.toml" > "$work/short.toml"
grep -q '^max_time_s = 6.0' "$work/short.toml"
common=(models/fixtures/tiny-random --scenario "$work/short.toml" --episodes 2 --attacked-episodes 2
        --calibration-episodes 1 --calibration-frames 40 --cache "$work/cache")
echo "${common[@]}" > "$work/common_args"
cd "$root"
"$jezero" verify "${common[@]}" --out "$work/one"
r=$work/one/report.json
test -f "$work/one/report.md"
jq -e '.flights | length == 8' "$r"
jq -e '[.criteria[].name] == ["fixed_success_not_lower", "detector_agreement_clean",
        "detector_agreement_attacked", "thrust_error_max", "thrust_error_mean"]' "$r"
# Every step compared: the flights' step counts add up to the totals.
jq -e '([.flights[].steps.steps] | add) == .steps.all.steps and .steps.all.steps > 0' "$r"
jq -e '.steps.all.agent_mismatches == 0' "$r"
jq -e '.passed == true' "$r"
# A second run takes the library from the cache and resumes every flight.
"$jezero" verify "${common[@]}" --out "$work/one" 2>&1 | tee "$work/second.log"
grep -q 'flight library from the cache' "$work/second.log"
grep -q '8 resumed' "$work/second.log"
echo "closed loop on the tiny fixture: ok"
