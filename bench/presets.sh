#!/usr/bin/env bash
# The paper's eleven specimens (docs/CALIBRATION.md): every preset at full size with the shipped
# defaults, two runs side by side with one engine thread each, then one table of the figures the
# calibration is judged by (bench/presets_table.py).
# Usage: bench/presets.sh BUILD OUT [SEEDS] [PRESETS]
#   SEEDS   comma-separated seeds (default 1)
#   PRESETS comma-separated presets (default A,B,...,K)
# Extra spec fields for every run: PRESET_SETS="test.normal_stress_kPa=300 ..." (--set each).
# Writes OUT/P-sS/ per run (result.json, curves.csv), OUT/presets.md and OUT/presets.csv.
set -euo pipefail
build=${1:?usage: presets.sh BUILD OUT [SEEDS] [PRESETS]}
out=${2:?usage: presets.sh BUILD OUT [SEEDS] [PRESETS]}
seeds=${3:-1}
presets=${4:-A,B,C,D,E,F,G,H,I,J,K}
bin=$build/shearbox
[ -x "$bin" ] || { echo "no $bin: build first (scripts/build $build)" >&2; exit 2; }
mkdir -p "$out"
runs=()
for p in ${presets//,/ }; do
  for s in ${seeds//,/ }; do runs+=("$p $s"); done
done
one() {  # one PRESET SEED: a run unless its result is already there (a rerun resumes)
  local dir=$out/$1-s$2 sets=() s
  for s in ${PRESET_SETS:-}; do sets+=(--set "$s"); done
  [ -s "$dir/result.json" ] && return 0
  if ! "$bin" run --preset "$1" --set seed="$2" --set numerics.threads=1 "${sets[@]}" \
       --out "$dir" >"$out/$1-s$2.log" 2>&1; then
    echo "preset $1 seed $2 failed: $(tail -c 400 "$out/$1-s$2.log")" >&2
  fi
}
export -f one
export bin out PRESET_SETS
started=$SECONDS
# Two at a time: the project's machines have two cores.
printf '%s\n' "${runs[@]}" | xargs -P 2 -L 1 bash -c 'one "$0" "$1"'
echo "${#runs[@]} runs in $((SECONDS - started)) s" >&2
python3 "$(dirname "$0")/presets_table.py" "$out"
