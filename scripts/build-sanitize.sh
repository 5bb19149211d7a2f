#!/usr/bin/env bash
# Configures and builds the sanitizer build (ASan + UBSan, -DEQ_SANITIZE=ON) into
# ./build-sanitize. With clang (the default when installed) it also builds the project loader's
# libFuzzer target (tests/fuzz). The benchmarks are left out: they are no tests.
set -euo pipefail
cd "$(dirname "$0")/.."
compiler=()
if command -v clang++ >/dev/null; then compiler=(-DCMAKE_CXX_COMPILER=clang++); fi
cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=Release -DEQ_SANITIZE=ON -DEQ_BUILD_BENCH=OFF \
  "${compiler[@]}" "$@" >/dev/null
cmake --build build-sanitize -j"$(nproc)"
