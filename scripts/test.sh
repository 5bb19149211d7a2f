#!/usr/bin/env bash
# Installs the dependencies (with Slurm, for the sweep test), builds and runs the whole test
# suite (CTest, Qt offscreen); test_sweep starts its own one-node Slurm (scripts/slurm-start.sh).
# With EQ_TEST_SANITIZE=1 it then builds with -DEQ_SANITIZE=ON (ASan + UBSan), runs the whole
# suite again there, and runs the project loader's libFuzzer target (clang) for a fixed time; any
# sanitizer report fails. That pass is not yet on by default: its time on a 2-core CI machine has
# not been measured (README, "Tests").
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh --slurm
bash scripts/build.sh
(cd build && QT_QPA_PLATFORM=offscreen ctest --output-on-failure -j"$(nproc)")
# EQ_TEST_ISA_BITS=1: same bits from an x86-64 (-DEQ_NATIVE_ISA=OFF) build as from this one
# (issue 17): builds only `equilibria` there (5.4 CPU-minutes without ccache, about 3 min on 2
# cores; 13 CPU-seconds with a warm ccache) and compares the fast projects' result files (about
# 2 min). Not on by default yet: on 2026-12-18 the human arm's stiffness eigenvalues in
# report.json still differed in the last bit (README, "Reproducibility").
if [ "${EQ_TEST_ISA_BITS:-0}" != 0 ]; then
  start=$(date +%s)
  bash scripts/check-isa-bits.sh build build-noisa
  echo "ISA bits check: $(( $(date +%s) - start )) s"
fi
if [ "${EQ_TEST_SANITIZE:-0}" != 0 ]; then
  start=$(date +%s)
  bash scripts/build-sanitize.sh
  (cd build-sanitize && QT_QPA_PLATFORM=offscreen ctest --output-on-failure -j"$(nproc)")
  echo "sanitizer build + suite: $(( $(date +%s) - start )) s"
  start=$(date +%s)
  bash scripts/fuzz.sh
  echo "libFuzzer build + run: $(( $(date +%s) - start )) s"
fi
