#!/usr/bin/env bash
# Screenshots of the workbench as a new user meets it, at 1600x900 and 1366x768 (issue 12):
# startup, mid-babbling, a reach, the circle evaluation playing, the stiffness ellipses (human arm)
# and the robot project (pneumatic robot, after a reach). Under Xvfb each shot is the whole X screen
# (ImageMagick's `import -window root`, taken by the scripted tour at each stage); without
# xvfb-run the window renders itself offscreen (QWidget::grab).
#   OUT_DIR/<W>x<H>/{startup,babbling,reach,circle,stiffness}.png
#   OUT_DIR/<W>x<H>/robot-{startup,babbling,reach}.png
#   OUT_DIR/workbench.png and OUT_DIR/panels/*.png: the window and each dock panel (offscreen)
# usage: scripts/screenshot.sh [OUT_DIR] [STEPS]
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/screenshots}
steps=${2:-150}
bin=${EQ_BIN:-build/app/equilibria}
[ -x "$bin" ] || bash scripts/build.sh
mkdir -p "$out"

QT_QPA_PLATFORM=offscreen "$bin" gui projects/human-arm-fast.json --screenshot "$out/workbench.png" \
  --steps "$steps" --size 1600x900 --panels "$out/panels"

# one tour per project and screen size; the tour exits when its last shot is saved
tour() {  # SIZE PROJECT PREFIX STEPS
  local size=$1 project=$2 prefix=$3 n=$4 dir="$out/$1"
  mkdir -p "$dir"
  # an empty option value is refused (exit 2): no --shot-prefix for the unprefixed shots
  local args=(gui "$project" --screenshot "$dir/${prefix}final.png" --steps "$n" --size "$size"
              --shots "$dir")
  [ -z "$prefix" ] || args+=(--shot-prefix "$prefix")
  if command -v xvfb-run >/dev/null && command -v import >/dev/null; then
    xvfb-run -a -s "-screen 0 ${size}x24" env -u QT_QPA_PLATFORM "$bin" "${args[@]}"
  else
    QT_QPA_PLATFORM=offscreen "$bin" "${args[@]}"
  fi
}
for size in 1600x900 1366x768; do
  tour "$size" projects/human-arm-fast.json "" "$steps"
  tour "$size" projects/pneumatic-robot-fast.json robot- 60
done
echo "screenshots: $out"
