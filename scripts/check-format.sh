#!/usr/bin/env bash
# Fails (exit 1) when a C++ file of the tree is not formatted as .clang-format says, listing the
# files and how to fix them; exit 77 (CTest: skipped) when clang-format is not installed.
#
#   scripts/check-format.sh          # check
#   scripts/check-format.sh --fix    # reformat in place
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
tool=$(command -v clang-format-14 || command -v clang-format || true)
if [ -z "$tool" ]; then
  echo "clang-format is not installed (apt-get install clang-format-14): format check skipped"
  exit 77
fi
mapfile -t files < <(cd "$root" && find app core widgets tests \( -name '*.cpp' -o -name '*.h' \) \
  -not -path 'tests/data/*' | sort)
cd "$root"
if [ "${1:-}" = "--fix" ]; then
  "$tool" -i "${files[@]}"
  exit 0
fi
bad=()
for f in "${files[@]}"; do
  if ! "$tool" --dry-run --Werror "$f" >/dev/null 2>&1; then bad+=("$f"); fi
done
if [ ${#bad[@]} -ne 0 ]; then
  echo "${#bad[@]} of ${#files[@]} files are not formatted (.clang-format, $("$tool" --version)):"
  printf '  %s\n' "${bad[@]}"
  echo "fix: bash scripts/check-format.sh --fix"
  exit 1
fi
echo "${#files[@]} files formatted as .clang-format says"
