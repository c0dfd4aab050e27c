#!/bin/bash
# The periodic cell's step against the walled one (BM_StepPeriodic), round after round:
#   bench/periodic_ratio.sh ROUNDS KERNELS_BINARY [ANOTHER_BINARY ...]
# Each round runs every binary in turn (5 interleaved repetitions, one thread) and prints the
# periodic / walled ratios of the medians, for spheres and for AR 1.5 clumps. Alternating two
# binaries in the same rounds compares them on this noisy machine; quote the median of the rounds.
set -euo pipefail
rounds=${1:?rounds}
shift
[ $# -gt 0 ] || { echo "usage: $0 ROUNDS KERNELS_BINARY [ANOTHER_BINARY ...]" >&2; exit 2; }
for _ in $(seq "$rounds"); do
  for binary in "$@"; do
    OMP_NUM_THREADS=1 "$binary" --benchmark_filter=StepPeriodic --benchmark_repetitions=5 \
      --benchmark_enable_random_interleaving=true --benchmark_report_aggregates_only=true \
      --benchmark_format=json 2>/dev/null |
      python3 -c '
import json, sys
median = {b["name"]: b["real_time"] for b in json.load(sys.stdin)["benchmarks"]
          if b.get("aggregate_name") == "median"}
t = lambda shape, periodic: median[f"BM_StepPeriodic/shape:{shape}/periodic:{periodic}_median"]
print(f"{sys.argv[1]}  spheres {t(1, 1) / t(1, 0):.4f}  clumps {t(2, 1) / t(2, 0):.4f}"
      f"  (walled {t(1, 0):.4f} and {t(2, 0):.4f} ms per step)", flush=True)' "$binary"
  done
done
