#!/usr/bin/env bash
# A/B of two engine builds on the same scene (docs/BENCHMARKS.md, "Comparing two builds").
#
#   bench/ab_throughput.sh OLD_BINARY NEW_BINARY PAIRS [engine_throughput options...]
#   bench/ab_throughput.sh /tmp/old/engine_throughput build/bench/engine_throughput 8 \
#       --particles 10000 --threads 1 --steps 3000 --state /tmp/p10k.state
#
# Runs PAIRS pairs back to back, the two builds in alternating order (old first in odd pairs, new
# first in even ones). On the Skylake-SP machine of 2026-12-16 the first run of a back-to-back pair
# was at times the faster by 5-6 % whichever build it was (docs/BENCHMARKS.md), so an A/B in one
# order can measure the order as much as the change; the two orders' medians are printed apart,
# and a change is seen only if both agree. Pass --state FILE so every run shears the same grown packing (the first run grows it).
# With --threads 1 the runs are pinned to core 0 (taskset, if present).
# Prints per pair the two rates and new/old, then the median new/old for each order and overall.
set -euo pipefail
if [ $# -lt 3 ]; then
  sed -n '2,14p' "$0"
  exit 2
fi
old="$1"
new="$2"
pairs="$3"
shift 3
pin=()
if command -v taskset >/dev/null && [[ " $* " == *" --threads 1 "* ]]; then pin=(taskset -c 0); fi
rate() {
  "${pin[@]}" "$1" "${@:2}" 2>&1 | awk -F= '/particle_steps_per_s/{print $2}'
}
ratios=()
for p in $(seq 1 "$pairs"); do
  if ((p % 2)); then
    a=$(rate "$old" "$@")
    b=$(rate "$new" "$@")
    order="old first"
  else
    b=$(rate "$new" "$@")
    a=$(rate "$old" "$@")
    order="new first"
  fi
  r=$(awk -v a="$a" -v b="$b" 'BEGIN{printf "%.4f", b / a}')
  echo "pair $p ($order): old $a new $b new/old $r"
  ratios+=("$p:$r")
done
printf '%s\n' "${ratios[@]}" | python3 -c '
import sys, statistics as st
rows = [line.strip().split(":") for line in sys.stdin if line.strip()]
odd = [float(r) for p, r in rows if int(p) % 2]
even = [float(r) for p, r in rows if not int(p) % 2]
both = odd + even
fmt = lambda v: ("%.3f" % st.median(v)) if v else "-"
print("median new/old: old first %s (%d), new first %s (%d), all %s (%d)"
      % (fmt(odd), len(odd), fmt(even), len(even), fmt(both), len(both)))
'
