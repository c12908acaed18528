#!/usr/bin/env bash
# jezero pipeline on a tiny ensemble: the fixture with agent 1 flown as the
# mean of its network and a random draw's (jezero ensemble; agent 1, whose
# band the short episodes fly). The code
# generator emits the draw, the flight code flies the rounded mean, and the
# verifier's float pilot flies the float mean: the closed loop must agree
# within the thrust bound, clean and under FGSM on the mean.
set -euo pipefail
jezero=$1 root=$2 work=$3
cd "$root"
w=$work/ensemble
rm -rf "$w"
mkdir -p "$w"
"$jezero" inspect "$w/draw" --create-random 5 --tiny --frame-gap-steps 25 10 5 > "$w/draw.log" 2>&1 ||
  { tail -20 "$w/draw.log"; exit 1; }
"$jezero" ensemble models/fixtures/tiny-random --add "1:$w/draw" --out "$w/bundle" \
  --scenario "$work/short.toml" --episodes 1 --seed 4000000 > "$w/ensemble.log" 2>&1 ||
  { tail -20 "$w/ensemble.log"; exit 1; }
"$jezero" pipeline "$w/bundle" --out "$w/pipe" --scenario "$work/short.toml" \
  --episodes 1 --attacked-episodes 1 --calibration-episodes 1 --calibration-frames 40 --no-wcet \
  > "$w/pipe.log" 2>&1 || { tail -30 "$w/pipe.log"; exit 1; }
i=$w/pipe/index.json
jq -e '.passed == true' "$i"
test -s "$w/pipe/codegen/jezero_agent1_draw2.cpp"
test ! -e "$w/pipe/codegen/jezero_agent2_draw2.cpp"
grep -q "target::mean_round_all<kActions, 2>" "$w/pipe/codegen/jezero_flight.cpp"
grep -q "Agent 1 is an ensemble of 2 networks" "$w/pipe/codegen/report.md"
r=$w/pipe/verify/report.json
jq -e '.flights | length == 4' "$r"
# Both pilots flew the ensemble's band on every step and agreed within the bound.
jq -e '.steps.all.steps > 0 and .steps.all.steps_over_bound == 0 and .steps.all.agent_mismatches == 0' "$r"
jq -e '.steps.attacked.steps > 0' "$r"
echo "pipeline on a tiny ensemble: ok"
