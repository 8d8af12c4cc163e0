#!/usr/bin/env bash
# Runs a command against a real single-node Slurm started for it: munged, slurmctld and slurmd,
# without systemd, every config, state, spool and log file in a temporary directory. The
# daemons are stopped by pid when the command ends. Installs nothing (scripts/install-deps.sh
# lists slurm-wlm and munge).
# It all happens in a private network namespace (shoal-netns, in $SHOAL_BIN) whose only interface
# is loopback: nothing Slurm sends can leave the machine, and the ports cannot clash with
# anything outside. slurmd binds 127.0.0.1 (NoInAddrAny, NodeAddr=127.0.0.1); slurmctld binds
# every address of the namespace, that is loopback's. Slurm resolves names with AI_ADDRCONFIG,
# which ignores 127/8: an address of 10.254.0.1/32 on lo (inside the namespace) satisfies it.
#   slurm_cluster.sh CMD [ARGS...]     (CMD sees SLURM_CONF; $SLURM_TEST_DIR has the logs)
set -euo pipefail
if [[ $# -eq 0 ]]; then echo "usage: slurm_cluster.sh CMD [ARGS...]" >&2; exit 2; fi
if [[ "${SHOAL_IN_NETNS:-}" != 1 ]]; then
  exec "${SHOAL_BIN:?SHOAL_BIN must point at build/bin, where shoal-netns is}/shoal-netns" "$0" "$@"
fi
export PATH=$PATH:/usr/sbin:/sbin
if ip -o link | grep -qv ': lo:'; then
  echo "slurm_cluster.sh: this network namespace has more than loopback; refusing" >&2
  exit 1
fi
ip addr add 10.254.0.1/32 dev lo 2>/dev/null || true
for exe in munged mungekey slurmctld slurmd sinfo sbatch squeue scancel; do
  if ! command -v "$exe" >/dev/null && [[ ! -x /usr/sbin/$exe ]]; then
    echo "slurm_cluster.sh: $exe not found: install slurm-wlm and munge (scripts/install-deps.sh)" >&2
    exit 1
  fi
done
D=$(mktemp -d /tmp/shoal-slurm.XXXXXX)
chmod 0755 "$D"
pids=()
stop() {
  local rc=$?
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$p" 2>/dev/null || true
  done
  if [[ $rc -ne 0 ]]; then
    for f in slurmctld.log slurmd.log munged.log; do
      [[ -f $D/$f ]] && { echo "--- last lines of $f"; tail -n 15 "$D/$f"; } >&2
    done
  fi
  rm -rf "$D"
  exit $rc
}
trap stop EXIT
trap 'exit 143' TERM INT

host=$(hostname -s)
if ! getent hosts "$host" >/dev/null; then
  echo "slurm_cluster.sh: '$host' does not resolve; the daemons use 127.0.0.1 directly" >&2
fi
cpus=$(nproc)
mem_mb=$(awk '/MemTotal/ {print int($2 / 1024 / 2)}' /proc/meminfo)

# munge: its own key, socket and files; the socket directory must be mode 0755.
mkdir -p "$D/munge" "$D/state" "$D/spool"
chmod 0755 "$D/munge"
mungekey --create --keyfile="$D/munge.key" 2>/dev/null ||
  dd if=/dev/urandom of="$D/munge.key" bs=1024 count=1 status=none
chmod 0600 "$D/munge.key"
munged --foreground --force --socket="$D/munge/munge.socket" --key-file="$D/munge.key" \
  --pid-file="$D/munged.pid" --log-file="$D/munged.log" --seed-file="$D/munge.seed" \
  >"$D/munged.out" 2>&1 &
pids+=($!)
for _ in $(seq 50); do [[ -S $D/munge/munge.socket ]] && break; sleep 0.1; done
[[ -S $D/munge/munge.socket ]] || { echo "slurm_cluster.sh: munged did not start" >&2; exit 1; }

cat > "$D/slurm.conf" <<CONF
ClusterName=shoaltest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=16817
SlurmdPort=16818
CommunicationParameters=NoInAddrAny
AuthType=auth/munge
AuthInfo=socket=$D/munge/munge.socket
CredType=cred/munge
SlurmUser=$(id -un)
StateSaveLocation=$D/state
SlurmdSpoolDir=$D/spool
SlurmctldPidFile=$D/slurmctld.pid
SlurmdPidFile=$D/slurmd.pid
SlurmctldLogFile=$D/slurmctld.log
SlurmdLogFile=$D/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
ReturnToService=2
KillWait=5
InactiveLimit=0
MinJobAge=60
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$D/slurm.conf
export SLURM_TEST_DIR=$D
slurmctld -D -i -f "$SLURM_CONF" >"$D/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" >"$D/slurmd.out" 2>&1 &
pids+=($!)

# Wait for the node to be idle.
state=
for _ in $(seq 120); do
  for p in "${pids[@]}"; do
    kill -0 "$p" 2>/dev/null || { echo "slurm_cluster.sh: a daemon exited (pid $p)" >&2; exit 1; }
  done
  state=$(sinfo -h -n "$host" -o %T 2>/dev/null || true)
  [[ $state == idle ]] && break
  sleep 0.5
done
if [[ $state != idle ]]; then
  echo "slurm_cluster.sh: node $host not idle after 60 s (state '${state:-no answer}')" >&2
  exit 1
fi
echo "slurm_cluster.sh: single-node Slurm up: $host, $cpus CPUs, $mem_mb MB (in $D)" >&2
"$@"
