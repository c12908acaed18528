#!/usr/bin/env bash
# End to end: `jezero ensemble` puts a second bundle's agent 2 beside a
# first one's, evaluates the new bundle and records its figures; `jezero eval`
# flies the bundle it wrote to the same figures; the commands that compile
# one network per agent refuse it by the manifest's field; and a bad --add
# leaves nothing behind. KEEP=1 keeps the folder.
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
assert m["format_version"] == 8, m["format_version"]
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
# One network per agent: the code generator names the ensemble.
if "$jezero" codegen "$work/ens" --out "$work/gen" --scenario "$work/configs/seed1.toml" > "$work/codegen.log" 2>&1; then
  echo "codegen took an ensemble"; exit 1
fi
grep -q "agents\[1\].ensemble" "$work/codegen.log" || { cat "$work/codegen.log"; exit 1; }
grep -q "ensemble of 2 networks" "$work/codegen.log"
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
