#!/usr/bin/env bash
# End to end: `jezero ensemble` puts a second bundle's agent 2 beside a
# first one's, evaluates the new bundle and records its figures; `jezero eval`
# flies the bundle it wrote to the same figures; the attacked flights of
# `jezero train-detector` and `experiment` fly and attack it (they refused it
# until they flew the mean); the code generator emits every draw and their
# mean; and a bad --add leaves nothing behind.
# KEEP=1 keeps the folder.
source "$(dirname "$0")/smoke_lib.sh"

scenario_copy seed1.toml
# Two draws: random bundles with the scenario's networks and frame gaps.
for s in 1 2; do
  "$jezero" inspect "$work/run$s/bundle" --create-random "$s" --frame-gap-steps 25 10 5 \
    > "$work/make$s.log" 2>&1 || { tail -30 "$work/make$s.log"; exit 1; }
done
"$jezero" ensemble "$work/run1/bundle" --add "2:$work/run2/bundle" --out "$work/ens" \
  --scenario "$work/configs/seed1.toml" --episodes 6 --seed 4000000 > "$work/ensemble.log" 2>&1 ||
  { tail -30 "$work/ensemble.log"; exit 1; }
grep -q "networks per agent: agent 1: 1, agent 2: 2, agent 3: 1" "$work/ensemble.log"
cmp "$work/run1/bundle/agent2.onnx" "$work/ens/agent2.onnx"
"$jezero" inspect "$work/ens" > "$work/inspect.log" 2>&1
grep -q "flies the mean action of 2 networks: agent2.onnx and" "$work/inspect.log"
"$jezero" eval "$work/ens" --scenario "$work/configs/seed1.toml" --episodes 6 --seed 4000000 \
  --out "$work/eval" > "$work/eval.log" 2>&1 || { tail -30 "$work/eval.log"; exit 1; }
python3 - "$work" <<'PY'
import json, sys
w = sys.argv[1]
m = json.load(open(f"{w}/ens/manifest.json"))
assert m["format_version"] == 9, m["format_version"]
assert [a["ensemble"] for a in m["agents"]] == [[], ["agent2_draw2.onnx"], []], m["agents"]
assert m["training"]["command"].startswith("jezero ensemble "), m["training"]["command"]
assert "(base trained by: " in m["training"]["command"], m["training"]["command"]
ev = json.load(open(f"{w}/eval/summary.json"))
assert ev["first_seed"] == 4000000 and ev["episodes"] == 6
fig = m["training"]["evaluation"]
assert abs(fig["success_rate"] - ev["agents"]["success_rate"]) < 1e-12
# Random networks seldom land: the fuel they burn says the flights are the same.
assert abs(fig["fuel_used_kg_mean"] - ev["agents"]["all"]["fuel_used_kg"]["mean"]) < 1e-9, fig
assert m["training"]["evaluation"]["first_seed"] == 4000000
print("ensemble written, its figures reproduced by jezero eval:", ev["agents"]["outcomes"])
PY
# The attacked flights take the ensemble (its bands fly and are attacked as
# their mean): on short episodes and few flights, the SHAP data set and
# detector of `train-detector` (the bundle it exports keeps the draws) and
# `experiment table6`.
sed "${attack_budget[@]}" "$work/configs/seed1.toml" > "$work/configs/attack.toml"
cp -r "$work/ens" "$work/ens-detector"
"$jezero" train-detector "$work/ens-detector" --scenario "$work/configs/attack.toml" \
  --data "$work/data" > "$work/train_detector.log" 2>&1 || { tail -30 "$work/train_detector.log"; exit 1; }
[ -s "$work/data/dataset.bin" ] || { echo "no data set of the ensemble"; exit 1; }
grep -q '"samples": 36' "$work/data/dataset.json" || { cat "$work/data/dataset.json"; exit 1; }
python3 - "$work" <<'PY'
import json, sys
w = sys.argv[1]
m = json.load(open(f"{w}/ens-detector/manifest.json"))
assert [a["ensemble"] for a in m["agents"]] == [[], ["agent2_draw2.onnx"], []], m["agents"]
assert "detector_test_accuracy" in m["training"]["evaluation"], m["training"]["evaluation"]
print("train-detector flew and attacked the ensemble; its bundle keeps the draws")
PY
"$jezero" experiment table6 "$work/ens" --scenario "$work/configs/attack.toml" --navigation-flights 2 \
  --out "$work/t6" > "$work/table6.log" 2>&1 || { tail -30 "$work/table6.log"; exit 1; }
python3 -c "import json,sys; t=json.load(open(sys.argv[1])); assert len(t['rows']) == 2, t['rows']" \
  "$work/t6/table6.json"
# The code generator emits each draw and the band's mean (synthetic
# calibration: the flights are the verifier's business).
"$jezero" codegen "$work/ens" --calibration synthetic --frames 8 --out "$work/gen" \
  > "$work/codegen.log" 2>&1 || { tail -30 "$work/codegen.log"; exit 1; }
[ -s "$work/gen/jezero_agent2_draw2.cpp" ] || { ls "$work/gen"; exit 1; }
[ ! -e "$work/gen/jezero_agent1_draw2.cpp" ] || { echo "agent 1 has no draws"; exit 1; }
grep -q "target::mean_round_all<kActions, 2>" "$work/gen/jezero_flight.cpp"
grep -q "Agent 2 is an ensemble of 2 networks" "$work/gen/report.md"
# A draw that is the base's own network: refused before anything is written.
if "$jezero" ensemble "$work/run1/bundle" --add "2:$work/run1/bundle" --out "$work/same" \
  --scenario "$work/configs/seed1.toml" --episodes 2 > "$work/same.log" 2>&1; then
  echo "the base's own agent 2 was added"; exit 1
fi
grep -q "the base bundle's own agent 2" "$work/same.log" || { cat "$work/same.log"; exit 1; }
[ ! -e "$work/same" ] || { echo "a refused ensemble left $work/same behind"; exit 1; }
# An existing bundle is not overwritten.
if "$jezero" ensemble "$work/run1/bundle" --add "2:$work/run2/bundle" --out "$work/ens" \
  --scenario "$work/configs/seed1.toml" --episodes 2 > "$work/again.log" 2>&1; then
  echo "an existing bundle was overwritten"; exit 1
fi
grep -q "already holds a bundle" "$work/again.log"
echo "ensemble smoke passed"
