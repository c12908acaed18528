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
# sed arguments that shrink the attack work to seconds: short episodes, a
# few epochs, a small SHAP data set of two eps, one flight per experiment.
attack_budget=(
  -e 's/^max_time_s = .*/max_time_s = 12.0/'
  -e 's/^max_epochs = .*/max_epochs = 3/'
  -e 's/^clean_samples = .*/clean_samples = 24/'
  -e 's/^attacked_per_eps = .*/attacked_per_eps = 6/'
  -e 's/^eps_255 = .*/eps_255 = [5.0, 20.0]/'
  -e 's/^flights_per_chunk = .*/flights_per_chunk = 2/'
  -e 's/^experiment_episodes = .*/experiment_episodes = 1/'
  -e 's/^benign_episodes = .*/benign_episodes = 1/'
)

scenario_copy() {
  local out="$work/configs/$1"
  shift
  mkdir -p "$work/configs"
  sed -e "s#^table = .*#table = \"$top/data/atmosphere/jezero_standin.csv\"#" "$@" \
    "$top/configs/jezero.toml" > "$out"
}
