#!/usr/bin/env bash
# A throw-away single-node Slurm on this machine, for the wedge tests (docs/wedges.md): munged,
# slurmctld and slurmd as root, every file (config, key, socket, state, logs) under DIR, on free
# ports, so it touches nothing of a system Slurm or MUNGE. Needs root and Debian's slurm-wlm and
# munge packages (scripts/setup.sh installs them).
#
#   scripts/start_local_slurm.sh DIR     start; prints SLURM_CONF=DIR/slurm.conf once the node is idle
#   scripts/start_local_slurm.sh --stop DIR
#
# Clients find the cluster with `export SLURM_CONF=DIR/slurm.conf`.
set -euo pipefail

stop() {
  local dir=$1 name pid
  for name in slurmd slurmctld munged; do
    [ -f "$dir/$name.pid" ] || continue
    pid=$(cat "$dir/$name.pid")
    # Only a process of ours: its command line must be the daemon we started.
    if [ -n "$pid" ] && [ -r "/proc/$pid/cmdline" ] && tr '\0' ' ' < "/proc/$pid/cmdline" | grep -q "$name"; then
      kill "$pid" 2>/dev/null || true
      for _ in $(seq 50); do [ -d "/proc/$pid" ] || break; sleep 0.1; done
      [ -d "/proc/$pid" ] && kill -9 "$pid" 2>/dev/null || true
    fi
    rm -f "$dir/$name.pid"
  done
}

if [ "${1:-}" = "--stop" ]; then
  stop "${2:?usage: $0 --stop DIR}"
  exit 0
fi
dir=$(realpath -m "${1:?usage: $0 DIR}")
for p in munged slurmctld slurmd sbatch; do
  command -v "$p" >/dev/null || { echo "start_local_slurm: $p is not installed (apt-get install slurm-wlm munge)" >&2; exit 2; }
done
[ "$(id -u)" -eq 0 ] || { echo "start_local_slurm: needs root (the daemons run as root here)" >&2; exit 2; }
mkdir -p "$dir/state" "$dir/spool"
chmod 700 "$dir"
trap 'stop "$dir"' ERR

free_port() { python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
ctld_port=$(free_port)
slurmd_port=$(free_port)
while [ "$slurmd_port" = "$ctld_port" ]; do slurmd_port=$(free_port); done
host=$(hostname -s)
# The node as slurmd sees the hardware, so slurmctld does not drain it for a CPU or memory mismatch.
node=$(slurmd -C | head -1)

dd if=/dev/urandom of="$dir/munge.key" bs=1024 count=1 status=none
chmod 400 "$dir/munge.key"
munged --force --socket="$dir/munge.socket" --key-file="$dir/munge.key" --pid-file="$dir/munged.pid" \
       --log-file="$dir/munged.log" --seed-file="$dir/munged.seed"

cat > "$dir/slurm.conf" <<EOF
ClusterName=molten-local
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$dir/munge.socket
CredType=cred/munge
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$dir/jobcomp.txt
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
KillWait=5
MinJobAge=300
$node NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$dir/slurm.conf"
slurmctld -c
slurmd

for _ in $(seq 150); do  # up to 30 s for the node to register
  if [ "$(sinfo -h -n "$host" -o %t 2>/dev/null)" = "idle" ]; then
    echo "SLURM_CONF=$SLURM_CONF"
    exit 0
  fi
  sleep 0.2
done
echo "start_local_slurm: the node did not become idle within 30 s; see $dir/slurmctld.log and $dir/slurmd.log" >&2
stop "$dir"
exit 1
