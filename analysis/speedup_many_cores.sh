#!/usr/bin/env bash
# Speedup curve beyond 2 threads (issue 6), prepared for a machine with 16+ cores:
# the three strategies, sizes ~10,000 and 51,800, 1-32 threads; a few minutes in all.
#   bash analysis/speedup_many_cores.sh [OUT_DIR]
# writes OUT_DIR/speedup_many_cores.csv (the benchmark table, whose pair_loop_bound column is
# the counted speedup each strategy's share-out allows) and bench_speedup.{png,csv,md}
# (the curve and its table, also `sphflow-analyze bench OUT_DIR` later).
set -euo pipefail
out=${1:-runs/bench}
mkdir -p "$out"
export NUMBA_NUM_THREADS=32
sphflow-bench --sizes 10000,51800 --threads 1,2,4,8,16,32 --parallel gather,strips,blocks \
  --steps 10 --repeats 3 --csv "$out/speedup_many_cores.csv"
sphflow-analyze bench "$out"
