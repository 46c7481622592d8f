#!/usr/bin/env bash
# Before/after figures of what the engine skips (docs/BENCHMARKS.md, "What is skipped"), each pair
# run back to back on the same machine, REPS times, alternating:
#  - rolling resistance off (mu_r = 0) against on (mu_r = 0.1);
#  - the frictionless path (mu = 0) against the general law at mu = 1e-300 (the same forces);
#  - the Verlet skin, 0.1 to 0.8 of the mean radius (list entries against rebuilds);
#  - one job on 2 threads against two 1-thread jobs side by side (total particle-steps/s).
# Usage: bench/skips.sh BUILD_DIR [REPS] [PARTICLES]
set -euo pipefail
tp="$1/bench/engine_throughput"
reps=${2:-2}
n=${3:-10000}
rate() { "$tp" --particles "$n" --steps 10000 "$@" 2>/dev/null | awk -F= '/particle_steps_per_s/{print $2}'; }
for r in $(seq 1 "$reps"); do
  echo "rolling off $(rate --rolling 0) on $(rate --rolling 0.1)"
done
for r in $(seq 1 "$reps"); do
  echo "frictionless path $(rate --friction 0) general law at mu=1e-300 $(rate --friction 1e-300)"
done
for s in 0.1 0.2 0.4 0.8; do
  "$tp" --particles "$n" --steps 10000 --skin "$s" 2>/dev/null |
    awk -v s="$s" '/rebuilds/{for(i=1;i<=NF;i++){if($i=="entries/particle")e=$(i+1); if($i=="rebuilds")b=$(i+1)}}
                   /particle_steps_per_s/{split($0,a,"="); print "skin " s " x mean r: list entries/particle " e " rebuilds/10000 steps " b " rate " a[2]}'
done
small=${SIDE_BY_SIDE_PARTICLES:-2400}
for r in $(seq 1 "$reps"); do
  two=$("$tp" --particles "$small" --steps 40000 --threads 2 2>/dev/null | awk -F= '/particle_steps_per_s/{print $2}')
  "$tp" --particles "$small" --steps 40000 --threads 1 2>/dev/null | awk -F= '/particle_steps_per_s/{print $2}' > /tmp/skips.a.$$ &
  "$tp" --particles "$small" --steps 40000 --threads 1 2>/dev/null | awk -F= '/particle_steps_per_s/{print $2}' > /tmp/skips.b.$$
  wait
  echo "$small disks: one job on 2 threads $two; two 1-thread jobs side by side $(cat /tmp/skips.a.$$) + $(cat /tmp/skips.b.$$) = $(python3 -c "print('%.4g' % ($(cat /tmp/skips.a.$$) + $(cat /tmp/skips.b.$$)))")"
  rm -f /tmp/skips.a.$$ /tmp/skips.b.$$
done
