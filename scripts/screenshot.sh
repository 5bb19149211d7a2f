#!/usr/bin/env bash
# Renders the workbench to PNG after a short run: open the project, babble STEPS samples, run the
# grid evaluation, reach a target with feedback and raise co-contraction, then save the window.
#   1. workbench.png: the window renders itself (QWidget::grab), offscreen, no display needed;
#      panels/*.png: each dock panel, its tab raised;
#   2. workbench-xvfb.png: under Xvfb, the whole X screen captured with ImageMagick's `import`,
#      as a user would see it (when xvfb-run and import are installed).
# usage: scripts/screenshot.sh [OUT_DIR] [PROJECT] [STEPS]
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/screenshots}
project=${2:-projects/human-arm-fast.json}
steps=${3:-150}
bin=${EQ_BIN:-build/app/equilibria}
[ -x "$bin" ] || bash scripts/build.sh
mkdir -p "$out"

QT_QPA_PLATFORM=offscreen "$bin" gui "$project" --screenshot "$out/workbench.png" \
  --steps "$steps" --size 1600x1000 --panels "$out/panels"

if command -v xvfb-run >/dev/null && command -v import >/dev/null; then
  rm -f "$out/.grabbed.png"
  xvfb-run -a -s "-screen 0 1600x1000x24" bash -c '
    set -e
    "$0" gui "$1" --screenshot "$2/.grabbed.png" --steps "$3" --size 1600x1000 --hold 3 &
    app=$!
    for _ in $(seq 600); do [ -s "$2/.grabbed.png" ] && break; sleep 0.2; done
    sleep 1
    import -window root "$2/workbench-xvfb.png"
    wait $app
  ' "$bin" "$project" "$out" "$steps"
  rm -f "$out/.grabbed.png"
  echo "screenshot: $out/workbench-xvfb.png (Xvfb screen)"
fi
