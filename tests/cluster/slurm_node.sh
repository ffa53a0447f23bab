#!/usr/bin/env bash
# A one-node Slurm on this machine, from Debian's slurm-wlm and munge, in a
# folder of its own: tests/cluster/slurm_node.sh start DIR | stop DIR.
# start writes DIR/slurm.conf (clients need SLURM_CONF=DIR/slurm.conf),
# starts munged, slurmctld and slurmd, and waits until the node is idle;
# stop ends every daemon it started and waits until they are gone.
set -euo pipefail
cmd="${1:-}" dir="${2:-}"
[[ -n "$cmd" && -n "$dir" ]] || { echo "usage: slurm_node.sh start|stop DIR" >&2; exit 2; }

stop() {
  local f pid
  for f in slurmd slurmctld munged; do
    [[ -f "$dir/$f.pid" ]] || continue
    pid=$(cat "$dir/$f.pid")
    kill "$pid" 2>/dev/null || true
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
    rm -f "$dir/$f.pid"
  done
}

if [[ "$cmd" == stop ]]; then
  stop
  exit 0
fi
[[ "$cmd" == start ]] || { echo "slurm_node.sh: unknown command '$cmd'" >&2; exit 2; }
for b in munged slurmctld slurmd sinfo; do
  command -v "$b" >/dev/null || { echo "slurm_node.sh: $b not found (scripts/setup --cluster installs slurm-wlm and munge)" >&2; exit 1; }
done
rm -rf "$dir"
mkdir -p "$dir/state" "$dir/spool"
trap 'stop' ERR   # a daemon that does not start: the others are stopped
head -c 1024 /dev/urandom > "$dir/munge.key"
chmod 600 "$dir/munge.key"
munged --force --key-file="$dir/munge.key" --socket="$dir/munge.socket" --pid-file="$dir/munged.pid" \
  --log-file="$dir/munged.log" --seed-file="$dir/munged.seed"
node=$(hostname -s)
# Ports of our own, away from a system Slurm's 6817/6818.
cat > "$dir/slurm.conf" <<EOF
ClusterName=capstan-test
SlurmctldHost=$node
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$dir/munge.socket
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
SlurmctldPort=16817
SlurmdPort=16818
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MpiDefault=none
NodeName=$node CPUs=$(nproc) State=UNKNOWN
PartitionName=capstan Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$dir/slurm.conf"
slurmctld -i
slurmd
for _ in $(seq 100); do
  if sinfo -h -o '%T' 2>/dev/null | grep -q idle; then exit 0; fi
  sleep 0.2
done
echo "slurm_node.sh: the node did not come up idle in 20 s; logs in $dir" >&2
stop
exit 1
