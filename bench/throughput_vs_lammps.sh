#!/usr/bin/env bash
# Engine throughput against LAMMPS in the same run (docs/BENCHMARKS.md): 1 000, 4 000, 10 000 and
# 40 000 disks, 1 and 2 threads / MPI ranks, interleaved so both see the same machine. Back to
# back, shearbox runs first in odd reps and LAMMPS first in even ones (so REPS >= 2 for both
# orders); with CONCURRENT=1 the 1-thread rows run side by side instead.
#
#   bench/throughput_vs_lammps.sh BUILD_DIR SCRATCH [REPS]
#   SIZES="10000" bench/throughput_vs_lammps.sh ...   (a subset of the sizes)
#   CONCURRENT=1 bench/throughput_vs_lammps.sh ...    (1-thread rows: both programs at once)
#
# With CONCURRENT=1 the 1-thread rows run the two programs at the same time, shearbox pinned to
# CPU 0 and LAMMPS to CPU 1 (taskset), shearbox again and again while LAMMPS runs (the median of
# those runs) so that it runs through LAMMPS's timed run. Back to back, a pair straddles the
# shared machine's slow and fast phases (one program's rate moves ±10–25 % between runs); side
# by side both see the same phase. They share the L3 cache and memory bandwidth, which slows both
# a little.
#
# LAMMPS: the peer input set of bench/lammps (gran/hertz/history, 2D, mu 0.5, the same
# diameters, stiffness and step), copied to SCRATCH. Its 10 000-disk packing is prepared by its
# own in.prep on its 125 x 80 lattice (shear0.data, made once per SCRATCH: about 6 minutes of
# the two cores; the data file is generated, so it is not in the repository); 1 000 and 4 000 by
# the same in.prep on a smaller lattice (40 x 25, 80 x 50 sites); 40 000 is the 10 000 packing
# replicated 2 x 2 (periodic, so the copies join seamlessly).
# Timed steps give each run >= ~10 s. Needs lmp, mpirun (apt-get install lammps openmpi-bin).
set -euo pipefail
BUILD=$(cd "$1" && pwd)
SCRATCH=$2
REPS=${3:-2}
PEER=$(cd "$(dirname "$0")/lammps" && pwd)
MPIRUN=${MPIRUN:-"mpirun -np 2 --allow-run-as-root --oversubscribe"}
mkdir -p "$SCRATCH"
cd "$SCRATCH"

prepare() {  # prepare N NX NY: a packing of NX x NY disks in lammps-N/shear0.data
  local n=$1 nx=$2 ny=$3 dir=lammps-$1
  mkdir -p "$dir"
  cp "$PEER"/in.* "$PEER"/pair_*.lmp "$dir"/
  if [ ! -f "$dir/shear0.data" ]; then
    sed -i "s/^region          box block 0 125 0 80/region          box block 0 $nx 0 $ny/" \
      "$dir/in.prep"
    (cd "$dir" && $MPIRUN lmp -in in.prep -log log.prep > prep.out 2>&1)
  fi
  rm -f "$dir/shear0.restart"  # every size starts from its data file (history rebuilt in warm-up)
}
# Only the sizes asked for: a preparation takes minutes of the two cores.
SIZES=${SIZES:-1000 4000 10000 40000}
case " $SIZES " in *" 1000 "*) prepare 1000 40 25 ;; esac
case " $SIZES " in *" 4000 "*) prepare 4000 80 50 ;; esac
case " $SIZES " in *" 10000 "* | *" 40000 "*) prepare 10000 125 80 ;; esac
case " $SIZES " in
  *" 40000 "*)  # the 10 000 packing replicated 2 x 2
    mkdir -p lammps-40000
    cp "$PEER"/in.* "$PEER"/pair_*.lmp lammps-10000/shear0.data lammps-40000/
    sed -i '/read_restart shear0.restart"$/a replicate       2 2 1' lammps-40000/in.shear ;;
esac

lammps_rate() {  # lammps_rate N NP STEPS -> particle-steps/s of the timed run
  local n=$1 np=$2 steps=$3 dir=lammps-$1 cmd=lmp log
  log=log.shear.np$np
  [ "$np" = 2 ] && cmd="$MPIRUN lmp"
  if [ -n "${PIN:-}" ]; then cmd="taskset -c $PIN $cmd"; log=$log.pinned; fi
  (cd "$dir" && $cmd -in in.shear -var pstyle hh -var nsteps "$steps" -var skin 7.0e-5 \
     -var newt on -var ndump 0 -log "$log" > /dev/null 2>&1)
  awk -v s="$steps" '/^TIMED_RUN_BEGIN/{on=1} /^TIMED_RUN_END/{on=0}
       on && /^Loop time of/{t+=$4; n=$(NF-1)} END{printf "%.4g", n*s/t}' "$dir/$log"
}
ours_rate() {  # ours_rate N THREADS STEPS
  ${PIN:+taskset -c "$PIN"} "$BUILD/bench/engine_throughput" --particles "$1" --threads "$2" \
    --steps "$3" 2>/dev/null |
    awk -F= '/particle_steps_per_s/{print $2}'
}
side_by_side() {  # side_by_side N STEPS -> "ours lammps", one thread and one rank, at once
  local n=$1 steps=$2 a b
  (PIN=1 lammps_rate "$n" 1 "$steps" > side.lammps) &
  local pid=$!
  # Runs of ours for as long as LAMMPS runs (one run as long would shear past the end of the
  # box), at least one and at most five; its rate is their median (the lower middle one of an
  # even count). How many fit depends on the machine: three on the AMD EPYC, one or two on the
  # Xeon Skylake-SP.
  a=$(k=0; while [ $k -lt 5 ] && { [ $k = 0 ] || kill -0 "$pid" 2>/dev/null; }; do
        PIN=0 ours_rate "$n" 1 "$steps"; k=$((k + 1)); done |
      sort -g | awk '{v[NR] = $1} END {print v[int((NR + 1) / 2)]}')
  wait "$pid"
  b=$(cat side.lammps)
  echo "$a $b"
}

# Which machine: the ratio depends on the processor (docs/BENCHMARKS.md, "Machines and method").
echo "# $(date -u +%F) $(lscpu | sed -n 's/^Model name: *//p')" \
  "($(awk -F': ' '/^cpu family/ {f = $2} /^model\t/ {m = $2} END {print "family " f ", model " m}' \
  /proc/cpuinfo)), $(nproc) cores"
echo "size threads rep shearbox lammps ratio"
for n in $SIZES; do
  steps=$(( 150000000 / n ))
  for t in 1 2; do
    for r in $(seq 1 "$REPS"); do
      s=$(( t == 1 ? steps : 2 * steps ))
      if [ "$t" = 1 ] && [ "${CONCURRENT:-0}" = 1 ]; then
        read -r a b < <(side_by_side "$n" "$s")
      elif ((r % 2)); then
        a=$(ours_rate "$n" "$t" "$s")
        b=$(lammps_rate "$n" "$t" "$s")
      else  # back to back in the other order in even reps (docs/BENCHMARKS.md, "Comparing two builds")
        b=$(lammps_rate "$n" "$t" "$s")
        a=$(ours_rate "$n" "$t" "$s")
      fi
      echo "$n $t $r $a $b $(python3 -c "print('%.2f' % ($a / $b))")"
    done
  done
done
