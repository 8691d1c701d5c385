#!/usr/bin/env bash
# A single-node Slurm on this machine for the sweep tests (tests/sweep_slurm.rs):
# munged, slurmctld and slurmd, all local, with the state wiped (a cold start).
# Debian 12 as root, no systemd: install first with
#   apt-get install -y --no-install-recommends slurmctld slurmd slurm-client munge
# Writes /etc/slurm/slurm.conf (refusing to replace one it did not write), so that
# sbatch, squeue and scontrol find the cluster without SLURM_CONF. Stop it with stop.sh
# beside this script. Idempotent: a running test cluster is stopped first.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
base=/var/lib/sediment-slurm          # state, spool, pid files and logs of this cluster
conf=/etc/slurm/slurm.conf
marker="# Written by sediment-mps tests/slurm/start.sh"

die() { echo "tests/slurm/start.sh: $*" >&2; exit 1; }
[ "$(id -u)" = 0 ] || die "must run as root"
for c in munged slurmctld slurmd sbatch scontrol sinfo; do
  command -v "$c" >/dev/null || die "$c is missing (apt-get install -y --no-install-recommends slurmctld slurmd slurm-client munge)"
done
if [ -e "$conf" ] && ! grep -qF "$marker" "$conf"; then
  die "$conf exists and was not written by this script; not replacing it"
fi

# A running test cluster from before: stop it, then start cold.
"$here/stop.sh" >/dev/null 2>&1 || true
rm -rf "$base"
mkdir -p "$base/ctld" "$base/d" "$base/log"

# Waits up to $1 seconds for the command after it to succeed.
wait_for() {
  local t=$1; shift
  for _ in $(seq $((t * 10))); do "$@" >/dev/null 2>&1 && return 0; sleep 0.1; done
  return 1
}

# Whether a live (not zombie: a killed daemon lingers as one for a second or two) process
# named $1 runs as user $2.
running() {
  local pid st
  for pid in $(pgrep -u "$2" -x "$1"); do
    st=$(sed 's/^.*) //' "/proc/$pid/stat" 2>/dev/null | cut -d' ' -f1)
    [ -n "$st" ] && [ "$st" != Z ] && [ "$st" != X ] && return 0
  done
  return 1
}

# munge: started as the munge user; ready when its socket exists (asking `munge -n`
# before that only fails slowly).
sock=/run/munge/munge.socket.2
if ! running munged munge; then
  install -d -o munge -g munge -m 0755 /run/munge
  install -d -o munge -g munge -m 0700 /var/lib/munge /var/log/munge
  [ -s /etc/munge/munge.key ] || runuser -u munge -- mungekey --create --keyfile=/etc/munge/munge.key
  rm -f "$sock" "$sock.lock"
  runuser -u munge -- /usr/sbin/munged --pid-file=/run/munge/munged.pid
  touch "$base/munged.ours"
  wait_for 20 test -S "$sock" || die "munged's socket $sock did not appear"
fi
munge -n | unmunge >/dev/null || die "munge does not work (munge -n | unmunge)"

host=$(hostname -s)
node=$(slurmd -C | head -1)
[[ "$node" == NodeName=* ]] || die "slurmd -C printed no node line: $node"
cat > "$conf" <<CONF
$marker: a single-node cluster for the tests.
ClusterName=sediment-test
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MailProg=/bin/true
SchedulerType=sched/builtin
SchedulerParameters=sched_interval=1,sched_min_interval=0,batch_sched_delay=0
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MinJobAge=600
KillWait=5
StateSaveLocation=$base/ctld
SlurmdSpoolDir=$base/d
SlurmctldPidFile=$base/slurmctld.pid
SlurmdPidFile=$base/slurmd.pid
SlurmctldLogFile=$base/log/slurmctld.log
SlurmdLogFile=$base/log/slurmd.log
$node NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF

slurmctld -c || die "slurmctld did not start: $(tail -5 "$base/log/slurmctld.log" 2>/dev/null)"
wait_for 30 scontrol ping || die "slurmctld does not answer scontrol ping: $(tail -5 "$base/log/slurmctld.log")"
slurmd || die "slurmd did not start: $(tail -5 "$base/log/slurmd.log" 2>/dev/null)"
idle() { sinfo -h -N -o %T | grep -qx idle; }
wait_for 60 idle || die "the node is not idle: $(sinfo -h -N -o '%N %T %E'); $(tail -5 "$base/log/slurmd.log")"
echo "slurm is up: $(sinfo -h -N -o '%N %T %c CPUs')"
