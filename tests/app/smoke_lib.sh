# Sourced by the smoke tests that fly a changed copy of the shipped scenario.
# $1 is the jezero binary, $2 the source tree; $work is a fresh folder,
# removed on exit unless KEEP=1.
set -euo pipefail
jezero="$1"
top="$2"
work=$(mktemp -d)
trap '[ -n "${KEEP:-}" ] || rm -rf "$work"' EXIT

# scenario_copy NAME [SED_ARGS...]: configs/jezero.toml with SED_ARGS applied,
# written to $work/configs/NAME, its data path made absolute (a scenario's
# paths are relative to its own folder).
scenario_copy() {
  local out="$work/configs/$1"
  shift
  mkdir -p "$work/configs"
  sed -e "s#^table = .*#table = \"$top/data/atmosphere/jezero_standin.csv\"#" "$@" \
    "$top/configs/jezero.toml" > "$out"
}
