#!/usr/bin/env bash
# Installs Equilibria's build and test dependencies from Debian 12 packages (nothing vendored).
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends \
  cmake make g++ qtbase5-dev libqt5svg5-dev libeigen3-dev libnlopt-cxx-dev libsundials-dev \
  libqcustomplot-dev clang libclang-rt-14-dev clang-format-14 xvfb xauth imagemagick ca-certificates >/dev/null
# --slurm: also a one-machine Slurm (scripts/slurm-start.sh) for the sweep backend's test
if [ "${1:-}" = "--slurm" ]; then
  $SUDO apt-get install -y -qq --no-install-recommends slurmctld slurmd slurm-client munge >/dev/null
  echo "slurm installed"
fi
echo "dependencies installed"
