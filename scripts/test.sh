#!/usr/bin/env bash
# Installs the dependencies, builds and runs the whole test suite (CTest, Qt offscreen); then
# builds with -DEQ_SANITIZE=ON (ASan + UBSan) and runs the whole suite again there, including a
# fixed-time run of the project loader's libFuzzer target. Any sanitizer report fails a test.
# EQ_TEST_SANITIZE=0 skips the sanitizer pass (a quick local check; CI runs both).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
(cd build && QT_QPA_PLATFORM=offscreen ctest --output-on-failure -j"$(nproc)")
if [ "${EQ_TEST_SANITIZE:-1}" != 0 ]; then
  start=$(date +%s)
  bash scripts/build-sanitize.sh
  (cd build-sanitize && QT_QPA_PLATFORM=offscreen ctest --output-on-failure -j"$(nproc)")
  echo "sanitizer build + suite: $(( $(date +%s) - start )) s"
fi
