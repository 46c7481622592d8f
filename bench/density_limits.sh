#!/usr/bin/env bash
# The limits of relative density (analysis/relative_density.hpp, docs/SCENE.md "Relative
# density"): the void ratio of the densest preparation (preparation friction 0: growth and
# consolidation frictionless) and of the loosest (kMaxPreparationFriction: friction 1 in both) at
# the reference stress, full size, shipped material, per size ratio and seed. Only the
# preparation matters: each run shears 0.1 mm with the analyses off.
# Usage: bench/density_limits.sh BUILD OUT [RATIOS] [SEEDS] [JOBS]
#   defaults: RATIOS 1.1,2.0,3.0,5.0  SEEDS 1,2  JOBS 2 (runs side by side, one thread each)
# Prints one row per ratio: e_min, e_max (means over the seeds) and each seed's values.
set -euo pipefail
build=${1:?usage: density_limits.sh BUILD OUT [RATIOS] [SEEDS] [JOBS]}
out=${2:?usage: density_limits.sh BUILD OUT [RATIOS] [SEEDS] [JOBS]}
ratios=${3:-1.1,2.0,3.0,5.0}
seeds=${4:-1,2}
jobs=${5:-2}
reference_kPa=100  # kDensityReferenceStress_kPa
mkdir -p "$out"
one() {  # one RATIO SEED FRICTION: a preparation, unless its result is there already
  local dir=$out/r$1-s$2-mu$3
  [ -s "$dir/result.json" ] && return 0
  "$build/shearbox" run --set specimen.dmax_over_dmin="$1" --set seed="$2" \
    --set specimen.growth_friction="$3" --set specimen.consolidation_friction="$3" \
    --set test.normal_stress_kPa="$reference_kPa" --set test.max_displacement_mm=0.1 \
    --set numerics.threads=1 --set analysis.window=false --set analysis.anisotropy=false \
    --set analysis.strain_field=false --set analysis.bands=false \
    --out "$dir" >"$dir.log" 2>&1 || echo "ratio $1 seed $2 friction $3 failed: $(tail -c 300 "$dir.log")" >&2
}
export -f one
export build out reference_kPa
for r in ${ratios//,/ }; do
  for s in ${seeds//,/ }; do printf '%s %s 0\n%s %s 1\n' "$r" "$s" "$r" "$s"; done
done | xargs -P "$jobs" -L 1 bash -c 'one "$0" "$1" "$2"'
python3 - "$out" "$ratios" "$seeds" <<'PY'
import json, sys
out, ratios, seeds = sys.argv[1], sys.argv[2].split(","), sys.argv[3].split(",")
def e(r, s, mu):
    p = json.load(open(f"{out}/r{r}-s{s}-mu{mu}/result.json"))["parameters"]
    return p["void_ratio"], p["order_psi6"]
print("| Dmax/Dmin | e_min | e_max | e_min by seed | e_max by seed | psi6 densest | psi6 loosest |")
print("|---|---|---|---|---|---|---|")
for r in ratios:
    lo = [e(r, s, 0) for s in seeds]
    hi = [e(r, s, 1) for s in seeds]
    mean = lambda v: sum(x[0] for x in v) / len(v)
    print(f"| {r} | {mean(lo):.4f} | {mean(hi):.4f} | {', '.join(f'{x[0]:.4f}' for x in lo)} | "
          f"{', '.join(f'{x[0]:.4f}' for x in hi)} | {sum(x[1] for x in lo)/len(lo):.2f} | "
          f"{sum(x[1] for x in hi)/len(hi):.2f} |")
PY
