#!/usr/bin/env bash
# End to end: `jezero train` at a tiny budget writes a run with its bundle,
# reports and learning curves; with DAgger validation on for agents 2 and 3,
# each report names the iterate it ships, that iterate is the best of the
# sequence (ties to the later one), judged on start states DAgger did not
# fly from, and each agent clones with its own bc_updates. KEEP=1 keeps the
# folder.
source "$(dirname "$0")/smoke_lib.sh"

scenario_copy tiny.toml -e 's/^dagger_validation_episodes = .*/dagger_validation_episodes = [0, 400, 400]/' \
  -e 's/^bc_updates = .*/bc_updates = [3000, 2000, 1000]/'
grep -q '^dagger_validation_episodes = \[0, 400, 400\]' "$work/configs/tiny.toml"
grep -q '^bc_updates = \[3000, 2000, 1000\]' "$work/configs/tiny.toml"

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
# Each agent clones with its own number of updates (scaled by the budget).
updates = [json.load(open(f"{run}/agent{k}_report.json"))["behaviour_cloning"]["updates"] for k in (1, 2, 3)]
assert updates[0] > updates[1] > updates[2] > 0, updates
print("DAgger iterate choice checked for agents 2 and 3; cloning updates", updates)
PY
if find "$work/run" -name '*.tmp*' | grep -q .; then echo "temporary file left behind"; exit 1; fi

# retrain NAME FROM TO [SCENARIO]: agents FROM..TO trained again into
# $work/NAME on the run's bundle; every agent outside FROM..TO must come out
# the bundle's own, byte for byte.
retrain() {
  local name=$1 from=$2 to=$3 scenario=${4:-$work/configs/tiny.toml}
  "$jezero" train --scenario "$scenario" --out "$work/$name" --budget-scale 0.003 \
    --agents-from "$work/run/bundle" --retrain-from "$from" --retrain-to "$to" > "$work/$name.log" 2>&1 ||
    { tail -30 "$work/$name.log"; exit 1; }
  for k in 1 2 3; do
    if ((k < from || k > to)); then
      cmp "$work/run/bundle/agent$k.onnx" "$work/$name/bundle/agent$k.onnx" ||
        { echo "adopted agent $k differs from the run's ($name)"; exit 1; }
    fi
  done
}
# Agents 1 and 2 adopted from the run's bundle, agent 3 trained again with the
# same seed: the adopted agents fly the same selection flights as the
# policies the run shipped, so they hand over the same states, and agent 3
# comes out byte for byte the run's own.
retrain adopt 3 3
cmp "$work/run/bundle/agent3.onnx" "$work/adopt/bundle/agent3.onnx" ||
  { echo "agent 3 differs from the run's"; exit 1; }
python3 - "$work/run" "$work/adopt" <<'PY'
import json, sys
run, adopt = sys.argv[1:]
for k in (1, 2):
    r = json.load(open(f"{run}/agent{k}_report.json"))["selection"]
    a = json.load(open(f"{adopt}/agent{k}_report.json"))
    assert a["adopted"]["file"] == f"agent{k}.onnx", a["adopted"]
    assert a["selection"]["adopted"] == r[r["shipped"]], (k, a["selection"], r)
m = json.load(open(f"{adopt}/bundle/manifest.json"))
assert "--agents-from" in m["training"]["command"], m["training"]
assert json.load(open(f"{adopt}/run.json"))["agents_from"]["retrain_from"] == 3
print("adopted agents 1 and 2 hand over as the run's; agent 3 retrained to the same bytes")
PY
# Agent 2 alone, and agent 1 alone, trained again below adopted agents: each
# flies the run's own two policies, and is judged by the landings the
# adopted agents make from its hand-overs.
retrain only2 2 2
retrain only1 1 1
python3 - "$work/run" "$work/only2" "$work/only1" <<'PY'
import json, sys, collections
run, only2, only1 = sys.argv[1:]
for k, adopted in ((1, True), (2, False), (3, True)):
    r = json.load(open(f"{only2}/agent{k}_report.json"))
    assert ("adopted" in r) == adopted, (k, list(r))
a = json.load(open(f"{only2}/run.json"))["agents_from"]
assert a["retrain_from"] == 2 and a["retrain_to"] == 2, a
assert "adopted" not in json.load(open(f"{only1}/agent1_report.json"))
def in_band(o):  # the outcome of the band flight alone, before the adopted agents flew on
    c = collections.Counter()
    for key, n in o.items():
        c[key.split("/")[0]] += n
    return dict(c)
for k, retrained in ((2, only2), (1, only1)):
    mine = json.load(open(f"{run}/agent{k}_report.json"))["selection"]
    sel = json.load(open(f"{retrained}/agent{k}_report.json"))["selection"]
    assert sel["goal"] == "handed_over/landed", sel
    landed = {}
    for p in ("sac", "cloned"):
        assert in_band(sel[p]) == mine[p], (k, p, sel[p], mine[p])
        for key in sel[p]:
            assert key.startswith("handed_over") == ("/" in key), key
        landed[p] = sum(n for key, n in sel[p].items() if key.endswith("/landed"))
    assert sel["shipped"] == ("sac" if landed["sac"] >= landed["cloned"] else "cloned"), (sel, landed)
    print(f"agent {k} retrained alone flies as the run's; judged by landing", landed,
          "ships", sel["shipped"], "(the run's own choice:", mine["shipped"] + ")")
PY
if python3 -c "import json,sys; a=json.load(open(sys.argv[1])); b=json.load(open(sys.argv[2])); sys.exit(a['selection']['shipped'] != b['selection']['shipped'])" \
  "$work/run/agent2_report.json" "$work/only2/agent2_report.json"; then
  cmp "$work/run/bundle/agent2.onnx" "$work/only2/bundle/agent2.onnx" ||
    { echo "agent 2 differs from the run's policy of the same name"; exit 1; }
fi
# Agent 1 retrained with nothing adopted below it is refused.
if "$jezero" train --scenario "$work/configs/tiny.toml" --out "$work/all1" --budget-scale 0.003 \
  --agents-from "$work/run/bundle" --retrain-from 1 > "$work/all1.log" 2>&1; then
  echo "--retrain-from 1 without --retrain-to was accepted"; exit 1
fi
grep -q -- "--retrain-from.*--retrain-to 1 or 2" "$work/all1.log" || { cat "$work/all1.log"; exit 1; }
# Judged by the target in view instead, agent 2 trained again is the run's own.
sed 's/^handover_judged_by = .*/handover_judged_by = "view"/' "$work/configs/tiny.toml" > "$work/configs/view.toml"
grep -q '^handover_judged_by = "view"' "$work/configs/view.toml"
retrain only2view 2 2 "$work/configs/view.toml"
cmp "$work/run/bundle/agent2.onnx" "$work/only2view/bundle/agent2.onnx" ||
  { echo "agent 2 judged by view differs from the run's"; exit 1; }
python3 -c "import json,sys; s=json.load(open(sys.argv[1]))['selection']; assert s['goal'] == 'handed_over', s" \
  "$work/only2view/agent2_report.json"
if "$jezero" train --scenario "$work/configs/tiny.toml" --out "$work/only3" --budget-scale 0.003 \
  --agents-from "$work/run/bundle" --retrain-from 3 --retrain-to 2 > "$work/only3.log" 2>&1; then
  echo "--retrain-to below --retrain-from was accepted"; exit 1
fi
grep -q -- "--retrain-to" "$work/only3.log" || { cat "$work/only3.log"; exit 1; }
# A resume must name the same source.
if "$jezero" train --scenario "$work/configs/tiny.toml" --out "$work/adopt" --budget-scale 0.003 \
  --resume > "$work/resume.log" 2>&1; then
  echo "resume without --agents-from was accepted"; exit 1
fi
grep -q -- "--agents-from" "$work/resume.log" || { cat "$work/resume.log"; exit 1; }
# An adopted ensemble: agent 2 flown as the mean of the run's network and
# a random draw's hands agent 3 other states than the run's agent 2 alone,
# and the new bundle keeps the ensemble. Below the retrained agents an
# ensemble would judge them: refused by its field.
"$jezero" inspect "$work/rand" --create-random 9 --widths-of "$work/configs/tiny.toml" > "$work/rand.log" 2>&1 ||
  { tail -30 "$work/rand.log"; exit 1; }
for k in 2 3; do
  "$jezero" ensemble "$work/run/bundle" --add "$k:$work/rand" --out "$work/ens$k" \
    --scenario "$work/configs/tiny.toml" --episodes 2 > "$work/ens$k.log" 2>&1 ||
    { tail -30 "$work/ens$k.log"; exit 1; }
done
"$jezero" train --scenario "$work/configs/tiny.toml" --out "$work/below_ens" --budget-scale 0.003 \
  --agents-from "$work/ens2" --retrain-from 3 > "$work/below_ens.log" 2>&1 ||
  { tail -30 "$work/below_ens.log"; exit 1; }
cmp "$work/run/bundle/agent2.onnx" "$work/below_ens/bundle/agent2.onnx"
if cmp -s "$work/adopt/bundle/agent3.onnx" "$work/below_ens/bundle/agent3.onnx"; then
  echo "agent 3 trained below the ensemble is the one trained below agent 2 alone"; exit 1
fi
python3 - "$work/below_ens" <<'PY'
import json, sys
d = sys.argv[1]
m = json.load(open(f"{d}/bundle/manifest.json"))
assert [a["ensemble"] for a in m["agents"]] == [[], ["agent2_draw2.onnx"], []], m["agents"]
r = json.load(open(f"{d}/agent2_report.json"))
assert r["adopted"]["ensemble"] == ["agent2_draw2.onnx"], r["adopted"]
print("agent 3 trained below an adopted ensemble; the bundle keeps it")
PY
if "$jezero" train --scenario "$work/configs/tiny.toml" --out "$work/above_ens" --budget-scale 0.003 \
  --agents-from "$work/ens3" --retrain-from 2 --retrain-to 2 > "$work/above_ens.log" 2>&1; then
  echo "an ensemble below the retrained agent was adopted"; exit 1
fi
grep -q "agents\[2\].ensemble" "$work/above_ens.log" || { cat "$work/above_ens.log"; exit 1; }
echo "train smoke test passed"
