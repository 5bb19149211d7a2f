#!/usr/bin/env bash
# Configures and builds the sanitizer build (ASan + UBSan, -DEQ_SANITIZE=ON) into
# ./build-sanitize, with the default compiler (g++). The benchmarks are left out: no tests.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=Release -DEQ_SANITIZE=ON -DEQ_BUILD_BENCH=OFF \
  "$@" >/dev/null
cmake --build build-sanitize -j"$(nproc)"
