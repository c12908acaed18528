#!/usr/bin/env bash
# jezero wcet on the tiny fixture with few samples: the report's files
# exist, every task and condition is in it, the Cortex-M7 image ran and
# the instruction counts of two runs of the same input are identical.
set -euo pipefail
jezero=$1 root=$2 out=$3
rm -rf "$out"
cd "$root"
"$jezero" wcet models/fixtures/tiny-random --out "$out" --episodes 1 --per-agent 4 \
  --codegen-frames 8 --repeat 4 --block 5 --mcu cortex-m7 --pair-period-us 1000
for f in report.md report.json report.png; do
  [ -s "$out/$f" ] || { echo "missing $out/$f"; exit 1; }
done
python3 - "$out/report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
conds = {(t["task"], t["condition"]) for t in r["host"]["tasks"]}
for task in ("gnc", "monitor"):
    for c in ("warm, alone", "cold, alone", "warm, co-runner", "cold, co-runner", "warm, both rate groups"):
        assert (task, c) in conds, (task, c)
for t in r["host"]["tasks"]:
    assert t["summary_us"]["n"] >= 8, t["condition"]
    assert t["pwcet_us"] >= t["summary_us"]["max"] > 0
    assert t["margin_us"] == t["deadline_us"] - t["pwcet_us"]
assert r["deadline_us"] == 200000
m7, = r["mcu"]
recs = m7["records"]
assert len(recs) == 6 and {x["agent"] for x in recs} == {1, 2, 3}
assert all(x["gnc_instructions"] > 1000 for x in recs)
assert m7["flight_code"]["rom_bytes"] > 0 and m7["stack"]["gnc"]["bytes"] > 0
assert r["stack"]["host"]["monitor"]["bytes"] > 0
print("wcet smoke: ok,", len(r["host"]["tasks"]), "task/condition sets,", len(r["warnings"]), "warnings")
PY
# Determinism of the instruction counts: the same image run again.
mapfile -t cmd < "$out/work/cortex-m7/wcet_mcu.run"
a=$(timeout 300 "${cmd[@]}" </dev/null 2>&1 | grep '^record')
b=$(timeout 300 "${cmd[@]}" </dev/null 2>&1 | grep '^record')
[ -n "$a" ] || { echo "the Cortex-M7 image printed no records"; exit 1; }
[ "$a" = "$b" ] || { echo "instruction counts differ between two runs"; exit 1; }
echo PASS
