#!/usr/bin/env bash
# Installs the dependencies, builds, and runs the main job. With a display: the desktop workbench
# on the bundled human arm. Headless (or EQ_HEADLESS=1): the paper's simulation experiment on it
# (settle at u0, then babbling, evaluations and a report in ./out/human-arm).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
# on a desktop (a display is set): the workbench on the bundled human arm
if [ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ] && [ -z "${EQ_HEADLESS:-}" ]; then
  exec ./build/app/equilibria gui projects/human-arm.json "$@"
fi
# headless: the paper's experiment, with a report
./build/app/equilibria settle projects/human-arm.json --u 0.23,0.1,0.1,0.1,0.2,0.1
./build/app/equilibria run projects/human-arm.json --out out/human-arm "$@"
