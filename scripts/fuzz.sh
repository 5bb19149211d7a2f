#!/usr/bin/env bash
# Builds the project loader's libFuzzer target with clang, ASan and UBSan into ./build-fuzz
# (only the loader and what it links) and runs it for EQ_FUZZ_SECONDS (default 60) from the
# bundled projects. A crash, a sanitizer report or a refusal without the file name fails.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=Release -DEQ_SANITIZE=ON -DEQ_BUILD_BENCH=OFF \
  -DCMAKE_CXX_COMPILER=clang++ -DEQ_FUZZ_SECONDS="${EQ_FUZZ_SECONDS:-60}" "$@" >/dev/null
cmake --build build-fuzz -j"$(nproc)" --target fuzz_project_loader
cd build-fuzz && ctest --output-on-failure -R '^fuzz_project_loader$'
