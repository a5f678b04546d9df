#!/usr/bin/env bash
# A single-node Slurm cluster on this machine, from Debian's packages (munge, slurmctld, slurmd, slurmdbd with a
# private MariaDB, so that sacct works): for running the workflow with --slurm here, and for its test.
#   tools/slurm_local.sh start   installs the packages if missing (tools/setup.sh --slurm), writes the
#                                configuration into $DCUPRL_SLURM_DIR (default /tmp/dcuprl-slurm) and starts the
#                                daemons; prints the export that points the Slurm commands at it
#   tools/slurm_local.sh stop    stops every daemon it started (by the pid files in that folder)
#   tools/slurm_local.sh env     prints the export line again
# The node has this machine's cores and 90 % of its memory; no cgroups (linuxproc tracking, no task plugin),
# so it runs inside containers too. Ports 16817-16819 and 16306 (MariaDB, 127.0.0.1 only). Root only: the
# daemons run as root.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
dir=${DCUPRL_SLURM_DIR:-/tmp/dcuprl-slurm}
cluster=dcuprl-local
node=$(hostname -s)
export SLURM_CONF=$dir/slurm.conf

daemons=(slurmd slurmctld slurmdbd mariadbd munged)

running() {  # running NAME: its pid file names a live process
  [ -f "$dir/$1.pid" ] && kill -0 "$(cat "$dir/$1.pid")" 2>/dev/null
}

wait_for() {  # wait_for WHAT SECONDS COMMAND...: until COMMAND succeeds
  local what=$1 seconds=$2
  shift 2
  local deadline=$((SECONDS + seconds))
  while [ $SECONDS -lt $deadline ]; do
    "$@" >/dev/null 2>&1 && return 0
    sleep 0.25
  done
  echo "slurm_local.sh: $what did not come up in $seconds s; logs in $dir/*.log" >&2
  tail -n 20 "$dir"/*.log >&2 || true
  return 1
}

stop() {
  for d in "${daemons[@]}"; do
    if running "$d"; then
      local pid
      pid=$(cat "$dir/$d.pid")
      kill "$pid" 2>/dev/null || true
      for _ in $(seq 40); do kill -0 "$pid" 2>/dev/null || break; sleep 0.25; done
      kill -9 "$pid" 2>/dev/null || true
    fi
    rm -f "$dir/$d.pid"
  done
}

write_config() {
  local cpus mem_mb
  cpus=$(nproc)
  mem_mb=$(awk '/MemTotal/ {printf "%d", $2 / 1024 * 0.9}' /proc/meminfo)
  mkdir -p "$dir/state" "$dir/spool" "$dir/db"
  cat > "$dir/slurm.conf" <<EOF
ClusterName=$cluster
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=16817
SlurmdPort=16818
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
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
MpiDefault=none
SwitchType=switch/none
ReturnToService=2
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
AccountingStorageType=accounting_storage/slurmdbd
AccountingStorageHost=127.0.0.1
AccountingStoragePort=16819
AccountingStoragePass=$dir/munge.socket
JobCompType=jobcomp/none
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=local Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
  cat > "$dir/slurmdbd.conf" <<EOF
AuthType=auth/munge
AuthInfo=socket=$dir/munge.socket
DbdHost=localhost
DbdAddr=127.0.0.1
DbdPort=16819
SlurmUser=root
PidFile=$dir/slurmdbd.pid
LogFile=$dir/slurmdbd.log
StorageType=accounting_storage/mysql
StorageHost=127.0.0.1
StoragePort=16306
StorageUser=root
StorageLoc=slurm_acct_db
EOF
  chmod 600 "$dir/slurmdbd.conf"
}

start() {
  [ "$(id -u)" -eq 0 ] || { echo "slurm_local.sh: the daemons run as root; run it as root" >&2; exit 2; }
  "$root/tools/setup.sh" --slurm >&2
  stop
  write_config
  [ -f "$dir/munge.key" ] || { dd if=/dev/urandom of="$dir/munge.key" bs=1024 count=1 2>/dev/null; chmod 400 "$dir/munge.key"; }
  munged --force --socket="$dir/munge.socket" --key-file="$dir/munge.key" --pid-file="$dir/munged.pid" \
    --log-file="$dir/munged.log" --seed-file="$dir/munged.seed"
  wait_for munged 10 munge -n -S "$dir/munge.socket"
  # MariaDB without grant tables: reachable from 127.0.0.1 only, for slurmdbd alone.
  [ -d "$dir/db/mysql" ] || mariadb-install-db --no-defaults --datadir="$dir/db" --user=root --skip-test-db \
    --auth-root-authentication-method=normal > "$dir/mariadb-install.log" 2>&1
  (mariadbd --no-defaults --datadir="$dir/db" --socket="$dir/mysql.sock" --port=16306 --bind-address=127.0.0.1 \
    --user=root --skip-grant-tables --pid-file="$dir/mariadbd.pid" --log-error="$dir/mariadbd.log" > /dev/null 2>&1 &)
  wait_for MariaDB 30 mariadb --no-defaults -h 127.0.0.1 -P 16306 -e "select 1"
  slurmdbd
  wait_for slurmdbd 30 sacctmgr -n list cluster
  sacctmgr -i add cluster "$cluster" > /dev/null 2>&1 || true
  sacctmgr -i add account dcuprl Cluster="$cluster" Description=local Organization=local > /dev/null 2>&1 || true
  sacctmgr -i add user root Account=dcuprl Cluster="$cluster" > /dev/null 2>&1 || true
  slurmctld
  wait_for slurmctld 30 scontrol ping
  slurmd
  wait_for "the node" 30 bash -c "sinfo -h -N -o %T | grep -qE '^(idle|mixed|allocated)'"
  echo "slurm_local.sh: cluster $cluster up ($(nproc) CPUs); daemons' logs in $dir" >&2
  echo "export SLURM_CONF=$SLURM_CONF"
}

case "${1:-}" in
  start) start ;;
  stop) stop ;;
  env) echo "export SLURM_CONF=$SLURM_CONF" ;;
  *) sed -n '2,11p' "$0"; exit 2 ;;
esac
