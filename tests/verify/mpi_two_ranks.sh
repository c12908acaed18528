#!/usr/bin/env bash
# mpirun -n 2 jezero verify gives the report of one process, byte for byte.
set -euo pipefail
jezero=$1 root=$2 work=$3
read -r -a common < "$work/common_args"
cd "$root"
rm -rf "$work/two"
mpirun -n 2 --oversubscribe "$jezero" verify "${common[@]}" --out "$work/two" 2>&1 | tee "$work/two.log"
grep -q 'verify rank 1' "$work/two.log"  # both ranks flew
cmp "$work/one/report.json" "$work/two/report.json"
echo "2 ranks == 1 rank"
