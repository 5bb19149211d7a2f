#!/usr/bin/env bash
# Runs the benchmarks (not tests) REPS times and leaves their JSON figures in OUT.
#   settle:   `equilibria bench` settles the human arm from rest for 200 random u
#   training: bench_training times the paper's incremental training schedule
#   run:      the whole paper experiment (`equilibria run`), timing breakdown in report.json
set -euo pipefail
cd "$(dirname "$0")/../.."
REPS=${REPS:-3}
OUT=${OUT:-bench-results}
mkdir -p "$OUT"
for r in $(seq 1 "$REPS"); do
  ./build/app/equilibria bench projects/human-arm.json --json "$OUT/settle-$r.json"
  ./build/tests/bench/bench_training --json "$OUT/training-$r.json"
  ./build/app/equilibria run projects/human-arm.json --out "$OUT/run-$r" > "$OUT/run-$r.txt"
done
echo "figures in $OUT/"
