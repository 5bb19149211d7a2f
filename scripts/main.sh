#!/usr/bin/env bash
# Installs the dependencies, builds, and runs the main job: the paper's simulation experiment on the
# bundled human arm (settle at u0, then babbling, evaluations and a report in ./out/human-arm).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
./build/app/equilibria settle projects/human-arm.json --u 0.23,0.1,0.1,0.1,0.2,0.1
./build/app/equilibria run projects/human-arm.json --out out/human-arm "$@"
