#!/usr/bin/env bash
# Side-by-side throughput against the peer code: alternates LIGGGHTS and g0lab on one case,
# ROUNDS times, and prints every JSON line (quote medians of the ratios: these machines are noisy).
# usage: bench/compare.sh CASE [ROUNDS]      (build first: scripts/setup.sh)
set -euo pipefail
case=${1:?usage: bench/compare.sh pour-spheres|pour-clumps-ar1.5 [rounds]}
rounds=${2:-3}
here=$(cd "$(dirname "$0")/.." && pwd)
peer=${G0LAB_PEER_RUNNER:-$here/../shared/bench/liggghts/run}
for ((k = 1; k <= rounds; ++k)); do
  "$peer" "$case"
  "$here/build/g0lab" bench "$case" --timed-threads 1,2
done
