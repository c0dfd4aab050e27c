#!/usr/bin/env bash
# Side-by-side throughput against the peer codes: alternates LIGGGHTS, LAMMPS (pour-spheres only:
# shared/bench has no LAMMPS clump case) and g0lab on one case, ROUNDS times, and prints every
# JSON line (quote medians of the ratios: these machines are noisy).
# usage: bench/compare.sh CASE [ROUNDS]      (build first: scripts/setup.sh)
# G0LAB_SETTLED=FILE times g0lab on a packing kept by `g0lab bench CASE --save-settled FILE`
# (the same packing in every round, and no settle); G0LAB_PEERS="liggghts lammps" picks peers.
set -euo pipefail
case=${1:?usage: bench/compare.sh pour-spheres|pour-clumps-ar1.5 [rounds]}
rounds=${2:-3}
here=$(cd "$(dirname "$0")/.." && pwd)
shared=${G0LAB_SHARED:-$here/../shared}
peers=${G0LAB_PEERS:-liggghts lammps}
settled=()
[[ -n ${G0LAB_SETTLED:-} ]] && settled=(--settled "$G0LAB_SETTLED")
for ((k = 1; k <= rounds; ++k)); do
  for peer in $peers; do
    runner=$shared/bench/$peer/run
    [[ -e $shared/bench/$peer/$case.in ]] || continue # no such case for this peer
    "$runner" "$case"
  done
  "$here/build/g0lab" bench "$case" --timed-threads 1,2 "${settled[@]}"
done
