#!/usr/bin/env bash
# Installs the dependencies (with Slurm, for the sweep test), builds and runs the whole test
# suite (CTest, Qt offscreen). test_sweep starts its own one-node Slurm (scripts/slurm-start.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh --slurm
bash scripts/build.sh
cd build && QT_QPA_PLATFORM=offscreen ctest --output-on-failure -j"$(nproc)"
