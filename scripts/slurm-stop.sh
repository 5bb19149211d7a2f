#!/usr/bin/env bash
# Stops the cluster of scripts/slurm-start.sh [STATE_DIR]: only the daemons it started (by the
# process ids it recorded), slurmd first.
set -uo pipefail
D="${1:-/tmp/equilibria-slurm}"
[ -f "$D/pids" ] || { echo "slurm-stop: no $D/pids (not started?)" >&2; exit 0; }
for name in slurmd slurmctld munged; do
  pid="$(awk -v n="$name" '$1 == n {print $2}' "$D/pids")"
  [ -n "$pid" ] || continue
  kill "$pid" 2>/dev/null || continue
  for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
  kill -9 "$pid" 2>/dev/null || true
done
rm -f "$D/pids" "$D/env"
echo "slurm-stop: stopped the cluster of $D"
