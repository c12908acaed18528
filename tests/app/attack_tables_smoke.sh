#!/usr/bin/env bash
# End to end on a tiny configuration: a random bundle, `jezero train-detector`
# (SHAP data set, detectors, export), a resumed rerun that reuses the chunks,
# and both `jezero experiment` tables, Markdown and JSON. KEEP=1 keeps the folder.
source "$(dirname "$0")/smoke_lib.sh"

scenario_copy tiny.toml "${attack_budget[@]}" \
    -e 's/^alarm_average_weight = .*/alarm_average_weight = 0.5/'

# The random agents take frames as far apart as the scenario makes them.
gaps=$(sed -n 's/^frame_gap_steps = \[\([0-9, ]*\)\].*/\1/p' "$work/configs/tiny.toml" | tr -d ',')
"$jezero" inspect "$work/bundle" --create-random 1 --frame-gap-steps $gaps > /dev/null
"$jezero" train-detector "$work/bundle" --scenario "$work/configs/tiny.toml" --data "$work/data"
for f in dataset.bin dataset.json detector_report.json plan.sha256 chunks/chunk_00000.bin; do
  [ -s "$work/data/$f" ] || { echo "missing $f"; exit 1; }
done
grep -q '"samples": 36' "$work/data/dataset.json" || { cat "$work/data/dataset.json"; exit 1; }
grep -q '"detector_test_accuracy"' "$work/bundle/manifest.json"
"$jezero" inspect "$work/bundle" > /dev/null
[ ! -e "$work/bundle.new" ] && [ ! -e "$work/bundle.old" ]

# Resume: the chunks are reused (same data set, byte for byte), also after
# the detector was exported into the bundle.
sum=$(sha256sum "$work/data/dataset.bin" | cut -d' ' -f1)
"$jezero" train-detector "$work/bundle" --scenario "$work/configs/tiny.toml" --data "$work/data" --stage data
[ "$sum" = "$(sha256sum "$work/data/dataset.bin" | cut -d' ' -f1)" ] || { echo "resume changed the data"; exit 1; }

"$jezero" experiment table5 "$work/bundle" --data "$work/data" --out "$work/out" > "$work/t5.txt"
grep -q "97.16 %" "$work/t5.txt"

# A false-alarm budget sets the exported threshold from the validation
# negatives: the manifest carries it, and table5 scores at it and at 0.5.
sed -e 's/^threshold_false_alarms = .*/threshold_false_alarms = 0.25/' \
    -e 's/^threshold_negatives = .*/threshold_negatives = "each_kind"/' "$work/configs/tiny.toml" > "$work/configs/budget.toml"
cp -r "$work/bundle" "$work/bundle-budget"
"$jezero" train-detector "$work/bundle-budget" --scenario "$work/configs/budget.toml" --data "$work/data" --stage detector
python3 - "$work/bundle-budget/manifest.json" "$work/data/detector_report.json" <<'PY'
import json, sys
m, r = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
t = r["exported_threshold"]
assert t["false_alarm_budget"] == 0.25 and t["exported"] != 0.5, t
# One threshold per exported detector, each read on its own validation negatives.
assert len(m["detector"]["thresholds"]) == len(m["detector"]["files"]) == len(t["exported"]), (m, t)
assert t["negatives"] == "each_kind", t
for got, want, d in zip(m["detector"]["thresholds"], t["exported"], t["per_detector"]):
    assert abs(got - want) < 1e-12 and d["threshold"] == want, (m["detector"], t)
    assert d["validation"]["fpr"] <= 0.25, d
    # The budget on each kind of negative apart: the highest threshold of them.
    kinds = [k["threshold"] for k in d["each_kind"].values()]
    assert d["threshold"] == max(kinds + [d["pooled_threshold"]]), d
assert t["validation"]["fpr"] <= 0.25, t
# The executive's alarm average comes from the scenario into the bundle.
assert m["detector"]["alarm_average_weight"] == t["alarm_average_weight"] == 0.5, (m, t)
PY
"$jezero" experiment table5 "$work/bundle-budget" --data "$work/data" --out "$work/out-budget" > "$work/t5b.txt"
grep -q "at the bundle's threshold" "$work/t5b.txt" || { cat "$work/t5b.txt"; exit 1; }
grep -q "training / test accuracy at 0.5" "$work/t5b.txt"

# Benign and after-attack negatives: their own quotas, in the plan (another
# folder); table5 reads the version-2 file (its few flights all fall in the
# training split here, so there is no benign test row to check).
"$jezero" train-detector "$work/bundle" --scenario "$work/configs/tiny.toml" --data "$work/data-benign" \
    --benign-samples 6 --after-attack-samples 4 --stage data
grep -q '"benign": 6' "$work/data-benign/dataset.json" || { cat "$work/data-benign/dataset.json"; exit 1; }
grep -q '"after_attack": 4' "$work/data-benign/dataset.json" || { cat "$work/data-benign/dataset.json"; exit 1; }
grep -q '"samples": 46' "$work/data-benign/dataset.json"
grep -q -- "--benign-samples 6 --after-attack-samples 4" "$work/data-benign/dataset.json"
# After-attack frames come from after their flight's window (the format of
# docs/attacks-and-detector.md).
python3 - "$work/data-benign/dataset.bin" <<'PY'
import struct, sys
b = open(sys.argv[1], "rb").read()
assert b[:8] == b"JZSHAP03"
F, A, N = struct.unpack_from("<3I", b, 8)
size, at = 28 + 8 * (A * F + F), 20
last_attacked, after = {}, []
for i in range(N):
    flight, step, agent, attacked, split, kind = struct.unpack_from("<6i", b, at + i * size)
    if attacked:
        last_attacked[flight] = max(step, last_attacked.get(flight, -1))
    elif kind == 2:
        after.append((flight, step))
assert len(after) == 4, after
for flight, step in after:
    assert step > last_attacked.get(flight, -1), (flight, step, last_attacked)
PY
"$jezero" experiment table5 "$work/bundle" --data "$work/data-benign" --out "$work/out-benign" > /dev/null

# Detectors that read the change since the step before: the bundle says so,
# Table 5 and table6 feed them the frame before, and the generated flight
# code reads it.
# They also declare an attack on 2 of the last 3 frames above the threshold
# (alarm_k_of_n), which the bundle, the flight code and table6 carry.
sed -e 's/^input = .*/input = "shap_and_change"/' -e 's/^alarm_k_of_n = .*/alarm_k_of_n = [2, 3]/' \
    "$work/configs/tiny.toml" > "$work/configs/change.toml"
cp -r "$work/bundle" "$work/bundle-change"
"$jezero" train-detector "$work/bundle-change" --scenario "$work/configs/change.toml" --data "$work/data" --stage detector
grep -q '"reads": "shap_and_change"' "$work/bundle-change/manifest.json"
python3 -c 'import json,sys; d=json.load(open(sys.argv[1]))["detector"]; assert d["alarm_k_of_n"] == [2, 3], d' \
    "$work/bundle-change/manifest.json"
grep -q '"input": "shap_and_change"' "$work/data/detector_report.json"
"$jezero" experiment table5 "$work/bundle-change" --data "$work/data" --out "$work/out-change" > /dev/null
# --vision-gain pins the navigation filter's vision gain over the scenario's
# recovery_vision_gain; the altimeter gain is still chosen, and the whole
# grid is still scored, with what the clean flights alone would choose.
"$jezero" experiment table6 "$work/bundle-change" --scenario "$work/configs/change.toml" --navigation-flights 2 \
    --vision-gain 0.15 --out "$work/out-change" --frames > /dev/null
python3 - "$work/out-change" <<'PY'
import collections, csv, json, sys
t6 = json.load(open(sys.argv[1] + "/table6.json"))
nav = t6["navigation"]
# The verdicts are 2 of the last 3 frames whose average of P is above the
# agent's threshold, from a descent's first monitored frame; Eq. 26 and
# the benign false alarms count them.
assert t6["alarm_k_of_n"] == [2, 3], t6["alarm_k_of_n"]
def suspect(x):  # the average above the threshold of the detector that saw it
    th = t6["thresholds"]  # one per detector: one for all agents, or agent k's
    return float(x["p_average"]) > th[int(x["agent"]) - 1 if len(th) > 1 else 0]
flights = collections.defaultdict(list)
for x in csv.DictReader(open(sys.argv[1] + "/table6_frames.csv")):
    flights[(x["kind"], x["eps_255"], x["seed"])].append(x)
correct = collections.Counter()
for (kind, eps, _), frames in flights.items():
    history = []
    for x in sorted(frames, key=lambda x: int(x["step"])):
        history.append(suspect(x))
        assert int(x["alarm"]) == (sum(history[-3:]) >= 2), x
        if kind == "fgsm":
            correct[eps] += int(x["alarm"]) == int(x["attacked"])
for r in t6["rows"]:
    assert correct["%g" % r["eps_255"]] == round(r["detection_accuracy"] * r["frames"]), r
for b in t6["benign"]:
    window = [x for k, fr in flights.items() if k[0] == b["perturbation"] for x in fr
              if x["attacked"] == "1"]
    alarms = sum(int(x["alarm"]) for x in window)
    assert alarms == b["alarms"], (b["perturbation"], alarms, b["alarms"])
    # The recovery reacts to every suspect frame, alarm or not.
    suspects = sum(suspect(x) for x in window)
    assert round(b["suspect_rate"] * b["frames"]) == suspects, (b, suspects)
assert t6["distrust_on"] == "suspect", t6["distrust_on"]
assert nav["vision_gain"] == 0.15 and nav["vision_gain_from"] == "--vision-gain", nav
gains = {g["vision_gain"] for g in nav["gain_search"]}
assert 0.15 in gains and len(gains) > 1, gains
best = min(g["rms_command_error"] for g in nav["gain_search"])
assert nav["clean_search_choice"]["rms_command_error"] == best, nav["clean_search_choice"]
pinned = [g for g in nav["gain_search"] if g["vision_gain"] == 0.15]
assert min(g["rms_command_error"] for g in pinned) == min(
    g["rms_command_error"] for g in pinned if g["altimeter_gain"] == nav["altimeter_gain"])
PY
grep -q "(from --vision-gain)" "$work/out-change/table6.md"
grep -q "in at least 2 of the last 3 judged frames" "$work/out-change/table6.md"
if "$jezero" experiment table6 "$work/bundle-change" --scenario "$work/configs/change.toml" \
    --vision-gain 1.5 --out "$work/out-bad" 2> "$work/bad-gain.txt"; then
  echo "--vision-gain 1.5 was accepted"; exit 1
fi
grep -q -- "--vision-gain: Value 1.5 not in range" "$work/bad-gain.txt"
"$jezero" codegen "$work/bundle-change" --out "$work/gen-change" --calibration synthetic --frames 4 > /dev/null
grep -q "inline constexpr bool kDetectorReadsChange = true;" "$work/gen-change/jezero_flight.hpp"
grep -q "inline constexpr int kDetectorSteps = 6;" "$work/gen-change/jezero_flight.hpp"
grep -q "inline constexpr int32_t kAlarmAtLeast = 2;" "$work/gen-change/jezero_flight.hpp"
grep -q "inline constexpr int32_t kAlarmOfLast = 3;" "$work/gen-change/jezero_flight.hpp"
"$jezero" experiment table6 "$work/bundle" --scenario "$work/configs/tiny.toml" --navigation-flights 6 --out "$work/out" --frames > "$work/t6.txt"
grep -q "48.67 %" "$work/t6.txt"
for f in table5.md table5.json table6.md table6.json; do
  [ -s "$work/out/$f" ] || { echo "missing $f"; exit 1; }
done
grep -q '"landing_success_with_recovery"' "$work/out/table6.json"
grep -q '"landing_success_holding_command"' "$work/out/table6.json"
grep -q '"recovery_threshold"' "$work/out/table6.json"
grep -q '"after_attack"' "$work/out/table6.json"  # where the false alarms are
grep -q '"after_attack_late"' "$work/out/table6.json"
grep -q '"gain_search"' "$work/out/table6.json"
grep -q '"vision_gain_from": "\[detector\] recovery_vision_gain"' "$work/out/table6.json"
grep -q "Navigation filter, fitted on 6 clean flights" "$work/t6.txt"
grep -q '"false_alarm_rate"' "$work/out/table6.json"
grep -q '"action_shift_random_noise"' "$work/out/table6.json"
# --frames: one row per monitored frame, the FGSM ones as many as Eq. 26 counts.
python3 - "$work/out" <<'PY'
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1] + "/table6_frames.csv")))
t6 = json.load(open(sys.argv[1] + "/table6.json"))
for r in t6["rows"]:
    fgsm = [x for x in rows if x["kind"] == "fgsm" and float(x["eps_255"]) == r["eps_255"]]
    assert len(fgsm) == r["frames"], (len(fgsm), r["frames"])
    assert sum(int(x["attacked"]) for x in fgsm) == r["attacked_frames"]
    assert all(0.0 <= float(x["p_attack"]) <= 1.0 for x in fgsm)
kinds = {x["kind"] for x in rows}
assert {"fgsm", "pgd"} <= kinds and any(k.startswith("brightness") for k in kinds), kinds
# Benign rows: the control first (the same windows, nothing changed), then
# the eight perturbations; the average is theirs alone, from their own rows.
b = t6["benign"]
assert b[0]["control"] and not any(r["control"] for r in b[1:]), [r["perturbation"] for r in b]
assert len(b) == 1 + len(t6["rows"]) + 3, len(b)
for r in b:
    logged = [x for x in rows if x["kind"] == r["perturbation"] and x["attacked"] == "1"]
    assert len(logged) == r["frames"], (r["perturbation"], len(logged), r["frames"])
    assert sum(c["frames"] for c in r["by_agent"].values()) == r["frames"]
    assert 0 <= r["flights_with_alarm"] <= r["flights"]
    assert (r["flights_with_alarm"] == 0) == (r["false_alarm_rate"] == 0)
rates = [r["false_alarm_rate"] for r in b[1:]]
avg = t6["benign_average"]
assert abs(avg["false_alarm_rate"] - sum(rates) / len(rates)) < 1e-12
assert abs(avg["worst_false_alarm_rate"] - max(rates)) < 1e-12
PY
grep -q "the control: the same windows through an untouched camera" "$work/out/table6.md"
grep -q "| flights with an alarm |" "$work/out/table6.md"

# The bench's DeepSHAP table scores the detector with each background on
# a data set's test frames.
# (Its flights must reach every band: the tiny scenario's 12 s do not.)
sed -e 's/^max_time_s = .*/max_time_s = 300.0/' "$work/configs/tiny.toml" > "$work/configs/bench.toml"
"$jezero" bench infer "$work/bundle" --scenario "$work/configs/bench.toml" --data "$work/data" \
  --out "$work/bench" --episodes 1 --per-agent 2 --repeat 1 --shap-inputs 2 --background 8 \
  --summaries 4 --mcu '' > /dev/null
# This tiny data set has no test frames (its few flights all fall in the
# training split), so the column stays empty; the bench still reads it.
grep -q '"accuracy_note": "the bundle.s detector on up to' "$work/bench/bench_infer.json" ||
  { cat "$work/bench/bench_infer.md"; exit 1; }
# Both builds of the generated code are timed beside the float peers.
grep -q '"fixed_native_ns"' "$work/bench/bench_infer.json" ||
  { cat "$work/bench/bench_infer.md"; exit 1; }
echo "attack tables smoke test passed"
