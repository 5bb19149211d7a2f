#!/usr/bin/env bash
# Starts a single-node Slurm cluster on this machine (localhost, no cgroups, no accounting) for
# the sweep tests and for trying `equilibria sweep --backend slurm`:
#     bash scripts/slurm-start.sh [STATE_DIR]      # default /tmp/equilibria-slurm
#     export SLURM_CONF=STATE_DIR/slurm.conf       # (printed at the end)
#     bash scripts/slurm-stop.sh [STATE_DIR]
# Needs root and Debian's slurmctld, slurmd, slurm-client and munge packages. Ports: 6817/6818,
# or EQ_SLURM_PORT and EQ_SLURM_PORT+1. Exit 0 when the node is idle; 3 when Slurm is not
# installed or we are not root; 1 when it does not come up (the logs are printed).
set -euo pipefail
D="${1:-/tmp/equilibria-slurm}"
PORT="${EQ_SLURM_PORT:-6817}"
if ! [[ "$PORT" =~ ^[0-9]+$ ]] || [ "$PORT" -lt 1024 ] || [ "$PORT" -gt 65534 ]; then
  echo "slurm-start: EQ_SLURM_PORT '$PORT' is not a port number in 1024-65534" >&2
  exit 3
fi

for cmd in slurmctld slurmd munged munge sinfo sbatch squeue; do
  if ! command -v "$cmd" >/dev/null 2>&1 && [ ! -x "/usr/sbin/$cmd" ]; then
    echo "slurm-start: $cmd not found; install with:" \
      "apt-get install slurmctld slurmd slurm-client munge" >&2
    exit 3
  fi
done
if [ "$(id -u)" -ne 0 ]; then
  echo "slurm-start: needs root (slurmd runs the jobs; SlurmUser=root in this test cluster)" >&2
  exit 3
fi
mkdir -p "$D/state" "$D/spool"
D="$(cd "$D" && pwd)"
: > "$D/pids"

# munge: reuse a running daemon, else start one as the munge user (the package made the key)
if ! (munge -n | unmunge) >/dev/null 2>&1; then
  mkdir -p /run/munge /var/log/munge /var/lib/munge
  chown munge:munge /run/munge /var/log/munge /var/lib/munge 2>/dev/null || true
  runuser -u munge -- /usr/sbin/munged
  for _ in $(seq 50); do (munge -n | unmunge) >/dev/null 2>&1 && break; sleep 0.1; done
  if [ -f /run/munge/munged.pid ]; then echo "munged $(cat /run/munge/munged.pid)" >> "$D/pids"; fi
fi
if ! (munge -n | unmunge) >/dev/null 2>&1; then
  echo "slurm-start: munge does not work (see /var/log/munge/munged.log)" >&2
  exit 1
fi

CORES="$(nproc)"
FREE_MB="$(awk '/MemAvailable/ {print int($2 / 1024)}' /proc/meminfo)"
MEM_MB=$(( FREE_MB * 3 / 4 ))
cat > "$D/slurm.conf" <<CONF
# one-node test cluster written by scripts/slurm-start.sh
ClusterName=equilibria
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=${PORT}
SlurmdPort=$(( PORT + 1 ))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=${D}/state
SlurmdSpoolDir=${D}/spool
SlurmctldPidFile=${D}/slurmctld.pid
SlurmdPidFile=${D}/slurmd.pid
SlurmctldLogFile=${D}/slurmctld.log
SlurmdLogFile=${D}/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
SchedulerType=sched/backfill
MailProg=/bin/true
ReturnToService=2
MinJobAge=600
KillWait=10
NodeName=localhost NodeAddr=127.0.0.1 Sockets=1 CoresPerSocket=${CORES} ThreadsPerCore=1 \
  RealMemory=${MEM_MB} State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$D/slurm.conf"

/usr/sbin/slurmctld -D -i -f "$SLURM_CONF" > "$D/slurmctld.out" 2>&1 &
echo "slurmctld $!" >> "$D/pids"
/usr/sbin/slurmd -D -N localhost -f "$SLURM_CONF" > "$D/slurmd.out" 2>&1 &
echo "slurmd $!" >> "$D/pids"

for _ in $(seq 150); do
  state="$(sinfo -h -n localhost -o %t 2>/dev/null || true)"
  if [ "$state" = "idle" ] || [ "$state" = "mix" ] || [ "$state" = "alloc" ]; then
    echo "export SLURM_CONF=$SLURM_CONF" > "$D/env"
    echo "slurm-start: node localhost is $state ($CORES CPUs, ${MEM_MB} MB); use it with:"
    echo "export SLURM_CONF=$SLURM_CONF"
    exit 0
  fi
  sleep 0.2
done
echo "slurm-start: the node did not become idle in 30 s (state '${state:-none}'); logs:" >&2
tail -n 20 "$D"/slurmctld.log "$D"/slurmd.log "$D"/slurmctld.out "$D"/slurmd.out >&2 || true
bash "$(dirname "$0")/slurm-stop.sh" "$D" || true
exit 1
