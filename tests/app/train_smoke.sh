#!/usr/bin/env bash
# End to end: `jezero train` at a tiny budget writes a run with its bundle,
# reports and learning curves; with DAgger validation on for agents 2 and 3,
# each report names the iterate it ships, that iterate is the best of the
# sequence (ties to the later one), judged on start states DAgger did not
# fly from. KEEP=1 keeps the folder.
source "$(dirname "$0")/smoke_lib.sh"

scenario_copy tiny.toml -e 's/^dagger_validation_episodes = .*/dagger_validation_episodes = [0, 400, 400]/'
grep -q '^dagger_validation_episodes = \[0, 400, 400\]' "$work/configs/tiny.toml"

"$jezero" train --scenario "$work/configs/tiny.toml" --out "$work/run" --budget-scale 0.003 > "$work/train.log" 2>&1 ||
  { tail -30 "$work/train.log"; exit 1; }
for f in run.json report.json bundle/manifest.json learning_curves.png learning_curve_agent3.csv; do
  [ -s "$work/run/$f" ] || { echo "missing output $f"; exit 1; }
done

python3 - "$work/run" <<'PY'
import json, sys
run = sys.argv[1]
assert json.load(open(f"{run}/run.json"))["state"] == "done"
a1 = json.load(open(f"{run}/agent1_report.json"))
assert "dagger_choice" not in a1 and "final_mse" in a1["behaviour_cloning"], "agent 1 has validation off"
for k in (2, 3):
    r = json.load(open(f"{run}/agent{k}_report.json"))
    choice = r["dagger_choice"]
    counts = [d["validation"]["goal_count"] for d in r["dagger"]] + [choice["last_iterate"]["goal_count"]]
    best = max(counts)
    expected = max(i for i, c in enumerate(counts) if c == best)
    assert choice["chosen_after_rounds"] == expected, (k, counts, choice)
    assert choice["chosen_goal_count"] == best, (k, counts, choice)
    assert r["behaviour_cloning"]["from_dagger_iterate"] == expected
    # Judged on the held-out half of agent k - 1's hand-overs.
    assert "odd half" in choice["validation_start_states"], choice
print("DAgger iterate choice checked for agents 2 and 3")
PY
if find "$work/run" -name '*.tmp*' | grep -q .; then echo "temporary file left behind"; exit 1; fi
echo "train smoke test passed"
