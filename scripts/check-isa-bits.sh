#!/usr/bin/env bash
# Same seed, same bits with and without -march=x86-64-v3 (issue 17): builds `equilibria` with
# -DEQ_NATIVE_ISA=OFF (baseline x86-64: SSE2, no FMA) next to the default build, runs the fast
# projects with both binaries (default kernels and EQ_LEARN_KERNELS=portable) and compares the
# run files byte for byte. Exit 0: same bits; 1: a difference (file and first line printed).
#
#   scripts/check-isa-bits.sh [DEFAULT_BUILD_DIR [BASELINE_BUILD_DIR]]   (defaults: build, build-noisa)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
default_build=${1:-$root/build}
noisa_build=${2:-$root/build-noisa}
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
jobs=$(nproc)

cmake -S "$root" -B "$default_build" -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" >/dev/null
cmake --build "$default_build" -j"$jobs" --target equilibria
cmake -S "$root" -B "$noisa_build" -DCMAKE_BUILD_TYPE=Release -DEQ_NATIVE_ISA=OFF \
  -DEQ_BUILD_GUI=OFF -DEQ_BUILD_TESTS=OFF -DEQ_BUILD_BENCH=OFF "${launcher[@]}" >/dev/null
start=$(date +%s)
cmake --build "$noisa_build" -j"$jobs" --target equilibria
echo "x86-64 (EQ_NATIVE_ISA=OFF) build of equilibria: $(( $(date +%s) - start )) s"

out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
status=0
for project in human-arm-fast pneumatic-robot-fast; do
  for kernels in default portable; do
    for build in default noisa; do
      dir=$build-build
      [[ $build == default ]] && bin=$default_build/app/equilibria || bin=$noisa_build/app/equilibria
      env_kernels=()
      [[ $kernels == portable ]] && env_kernels=(EQ_LEARN_KERNELS=portable)
      env "${env_kernels[@]}" "$bin" run "$root/projects/$project.json" --seed 1 \
        --out "$out/$project-$kernels-$build" >"$out/$project-$kernels-$build.log" 2>&1 || {
        echo "FAIL: $project ($kernels kernels, $dir) did not run:"; tail -5 "$out/$project-$kernels-$build.log"
        status=1; continue; }
    done
    # every result file the manifest hashes (report.json without its timings included)
    files=$(sed -n 's/^ *"path": "\(.*\)",$/\1/p' "$out/$project-$kernels-default/manifest.json")
    [[ -n $files ]] || { echo "FAIL: $project: no files in the default build's manifest"; status=1; }
    for f in $files; do
      a=$out/$project-$kernels-default/$f b=$out/$project-$kernels-noisa/$f
      hashes() { grep -A1 "\"path\": \"$f\"" "$1/manifest.json" | tail -1; }
      if ! cmp -s "$a" "$b" && [[ "$(hashes "${a%/*}")" != "$(hashes "${b%/*}")" ]]; then
        line=$(cmp "$a" "$b" 2>&1 | sed -n 's/.*line \([0-9]*\).*/\1/p')
        echo "DIFFERENT: $project, $kernels kernels: $f from line ${line:-?} (x86-64-v3 vs x86-64)"
        status=1
      fi
    done
    [[ $status == 0 ]] && echo "same bits: $project, $kernels kernels, x86-64-v3 and x86-64 builds" \
      "($(wc -w <<<"$files") result files)"
  done
done
exit $status
