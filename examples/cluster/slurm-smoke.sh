#!/usr/bin/env bash
# A real single-node Slurm in a temporary folder: installs slurm-wlm and munge if missing,
# writes a localhost slurm.conf (one node, 2 CPUs) and a munge key, starts munged, slurmctld
# and slurmd as child processes (stopped at exit), submits a sharded study as a job array with
# a merge job that depends on it, and compares the merged report byte for byte with the
# unsharded run. Exits 0 when they match.
#
#   bash examples/cluster/slurm-smoke.sh [path/to/mission]
#
# If the daemons cannot run here, it says why and exits 3 (the caller may fall back to
# examples/cluster/parallel-smoke.sh).
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
mission=${1:-$root/target/release/mission}
[ -x "$mission" ] || { echo "slurm-smoke: no mission binary at $mission" >&2; exit 1; }
mission=$(realpath "$mission")

missing=()
command -v sbatch >/dev/null || missing+=(slurm-wlm)
command -v munged >/dev/null || missing+=(munge)
if [ ${#missing[@]} -gt 0 ]; then
  echo "slurm-smoke: installing ${missing[*]}"
  sudo=""; [ "$(id -u)" -eq 0 ] || sudo=sudo
  $sudo apt-get update -q >/dev/null
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q "${missing[@]}" >/dev/null
fi

work=$(mktemp -d "${TMPDIR:-/tmp}/slurm-smoke.XXXXXX")
pids=()
stop() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  [ -n "${KEEP:-}" ] || rm -rf "$work"
}
trap stop EXIT
cant() {
  echo "slurm-smoke: Slurm cannot run here: $1" >&2
  for log in "$work"/*.log; do [ -f "$log" ] && { echo "--- $log" >&2; tail -5 "$log" >&2; }; done
  exit 3
}

host=$(hostname -s)
user=$(id -un)
port=$((20000 + RANDOM % 20000))
mkdir -p "$work/state" "$work/spool" "$work/out"

# munge: a fresh key and a private socket.
head -c 1024 /dev/urandom > "$work/munge.key"
chmod 400 "$work/munge.key"
munged --foreground --force --key-file="$work/munge.key" --socket="$work/munge.socket" \
  --pid-file="$work/munged.pid" --seed-file="$work/munge.seed" --log-file="$work/munged.log" \
  >/dev/null 2>&1 &
pids+=($!)
for _ in $(seq 50); do [ -S "$work/munge.socket" ] && break; sleep 0.1; done
[ -S "$work/munge.socket" ] || cant "munged did not start"

cat > "$work/slurm.conf" <<CONF
ClusterName=smoke
SlurmctldHost=$host
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
AuthInfo=socket=$work/munge.socket
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
SlurmdTimeout=30
NodeName=$host CPUs=2 State=UNKNOWN
PartitionName=smoke Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$work/slurm.conf

slurmctld -D -i -f "$SLURM_CONF" >/dev/null 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" >/dev/null 2>&1 &
pids+=($!)
ready=""
for _ in $(seq 100); do
  if sinfo -h -o '%T' 2>/dev/null | grep -qE '^(idle|mixed|allocated)'; then ready=yes; break; fi
  sleep 0.2
done
[ -n "$ready" ] || cant "the node did not come up ($(sinfo -h -o '%T %E' 2>&1 | head -1))"
echo "slurm-smoke: slurmctld and slurmd up on $host (port $port), node $(sinfo -h -o '%T')"

study="faults --controllers pid,standard --seeds 1"
echo "slurm-smoke: the unsharded run"
# shellcheck disable=SC2086
"$mission" $study --out "$work/whole" >/dev/null

echo "slurm-smoke: a job array of 3 shards and a merge job that depends on it"
export MISSION="$mission" OUT="$work/out" STUDY="$study"
array=$(sbatch --parsable --chdir="$work" --array=0-2 --export=ALL "$root/examples/cluster/study-shards.sbatch")
# --kill-on-invalid-dep: a failed shard cancels the merge instead of leaving it pending.
timeout 600 sbatch --wait --chdir="$work" --dependency="afterok:$array" --kill-on-invalid-dep=yes \
  --export=ALL "$root/examples/cluster/study-merge.sbatch" >/dev/null || {
  echo "slurm-smoke: the array or the merge job failed:" >&2
  for f in "$work"/mission-*.out; do echo "--- $f" >&2; tail -n 3 "$f" >&2; done
  exit 1
}
ls "$work/out"/records-faults-*-of-3.csv >/dev/null
for f in faults.txt faults.csv; do
  cmp "$work/whole/$f" "$work/out/merged/$f"
done
echo "slurm-smoke: 3 array tasks (job $array) merged by a dependent job: faults.txt and faults.csv byte-identical to the unsharded run"
