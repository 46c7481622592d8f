#!/usr/bin/env bash
# A/B of two engine builds on the same scene (docs/BENCHMARKS.md, "Comparing two builds").
#
#   bench/ab_throughput.sh OLD_BINARY NEW_BINARY PAIRS [engine_throughput options...]
#   bench/ab_throughput.sh /tmp/old/engine_throughput build/bench/engine_throughput 8 \
#       --particles 10000 --threads 1 --steps 3000 --state /tmp/p10k.state
#
# Runs PAIRS (even) pairs back to back, the two builds in alternating order (old first in odd
# pairs, new first in even ones). On the Xeon Skylake-SP, in two of four
# comparisons, the first run of a back-to-back pair was the faster by ~6 % whichever build it was
# (docs/BENCHMARKS.md), so an A/B in one order can measure the order as much as the change; the
# two orders' medians are printed apart, and a change is seen only if both agree. Pass --state FILE so every run shears
# the same grown packing: an untimed first run of the old build grows it if the file is missing.
# One-thread runs (no --threads, or --threads 1) are pinned to core 0 (taskset, if present).
# Prints per pair the two rates and new/old, then the median new/old for each order and overall.
set -euo pipefail
usage() {
  sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
}
[ $# -ge 3 ] || usage
old="$1"
new="$2"
pairs="$3"
shift 3
if ! [[ $pairs =~ ^[1-9][0-9]*$ ]] || ((pairs % 2)); then
  echo "PAIRS must be a positive even number, not '$pairs'" >&2
  exit 2
fi
for b in "$old" "$new"; do
  [ -x "$b" ] || {
    echo "not an executable: $b" >&2
    exit 2
  }
done
threads=1
args=("$@")
for ((k = 0; k + 1 < ${#args[@]}; ++k)); do
  [ "${args[k]}" = --threads ] && threads=${args[k + 1]}
done
pin=()
if command -v taskset >/dev/null && [ "$threads" = 1 ]; then pin=(taskset -c 0); fi
log=$(mktemp)
trap 'rm -f "$log"' EXIT
rate() {  # rate BINARY -> particle-steps/s of its timed shearing; its output shown on failure
  local r
  if ! "${pin[@]}" "$1" "${args[@]}" >"$log" 2>&1; then
    echo "$1 failed:" >&2
    cat "$log" >&2
    exit 1
  fi
  r=$(awk -F= '/particle_steps_per_s/{print $2}' "$log")
  [ -n "$r" ] || {
    echo "$1 printed no particle_steps_per_s:" >&2
    cat "$log" >&2
    exit 1
  }
  echo "$r"
}
rate "$old" >/dev/null  # untimed: grows the --state packing if needed, warms the caches
ratios=()
for p in $(seq 1 "$pairs"); do
  if ((p % 2)); then
    a=$(rate "$old")
    b=$(rate "$new")
    order="old first"
  else
    b=$(rate "$new")
    a=$(rate "$old")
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
fmt = lambda v: "%.3f" % st.median(v)
print("median new/old: old first %s (%d), new first %s (%d), all %s (%d)"
      % (fmt(odd), len(odd), fmt(even), len(even), fmt(odd + even), len(rows)))
'
