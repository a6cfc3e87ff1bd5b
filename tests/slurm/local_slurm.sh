# A single-node Slurm on this machine, for the launcher's tests: munged, slurmctld and
# slurmd with a config written into a temporary folder (ports 16817/16818, state, spool
# and logs inside it). Source it, then:
#   slurm_start DIR [LINE...]  starts the daemons (as root) with LINEs added to slurm.conf,
#                              exports SLURM_CONF, waits for the node to be idle
#   slurm_stop          stops what slurm_start started, by the pids it recorded
# Facts this relies on: ../shared/NOTES-slurm.md of the team, docs/cluster.md.

slurm_started_pids=()

slurm_start() {
  local dir=$1 host
  shift
  host=$(hostname)
  mkdir -p "$dir/state" "$dir/spool" "$dir/log"
  cat >"$dir/slurm.conf" <<CONF
ClusterName=colearntest
SlurmctldHost=$host
SlurmUser=root
SlurmctldPort=16817
SlurmdPort=16818
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldLogFile=$dir/log/ctld.log
SlurmdLogFile=$dir/log/d.log
SlurmctldPidFile=$dir/ctld.pid
SlurmdPidFile=$dir/d.pid
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MinJobAge=30
NodeName=$host CPUs=$(nproc) RealMemory=2000 State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
  local line
  for line in "$@"; do echo "$line" >>"$dir/slurm.conf"; done
  export SLURM_CONF=$dir/slurm.conf
  # munged: the key the package made; a socket and pid file of our own.
  mkdir -p /run/munge && chown munge:munge /run/munge 2>/dev/null || true
  if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
    /usr/sbin/munged --force --pid-file="$dir/munged.pid" || return 1
    local i
    for i in $(seq 50); do [[ -s "$dir/munged.pid" ]] && break; sleep 0.1; done
    slurm_started_pids+=("$(cat "$dir/munged.pid")")
  fi
  slurmctld -f "$dir/slurm.conf" || return 1
  local i
  for i in $(seq 100); do [[ -s "$dir/ctld.pid" ]] && break; sleep 0.1; done
  slurm_started_pids+=("$(cat "$dir/ctld.pid")")
  slurmd -f "$dir/slurm.conf" || return 1
  for i in $(seq 100); do [[ -s "$dir/d.pid" ]] && break; sleep 0.1; done
  slurm_started_pids+=("$(cat "$dir/d.pid")")
  for i in $(seq 300); do
    if sinfo --noheader --format=%t 2>/dev/null | grep -qE '^(idle|mix|alloc)'; then return 0; fi
    sleep 0.2
  done
  echo "local_slurm: the node did not come up; logs in $dir/log" >&2
  return 1
}

slurm_stop() {
  local pid i
  # slurmd and slurmctld first, munged last (they need it to say goodbye).
  for ((i = ${#slurm_started_pids[@]} - 1; i >= 0; --i)); do
    pid=${slurm_started_pids[$i]}
    kill "$pid" 2>/dev/null || continue
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
  done
  slurm_started_pids=()
}
