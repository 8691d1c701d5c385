#!/usr/bin/env bash
# Stops the test cluster that start.sh started: cancels its jobs, then stops slurmd,
# slurmctld and (if start.sh started it) munged, waiting for each to be gone.
set -uo pipefail
base=/var/lib/sediment-slurm

# Whether PID is still a live process: a killed daemon lingers for a second or two as a
# zombie, which `kill -0` counts as alive, so read its state from /proc.
alive() {
  local st
  st=$(sed 's/^.*) //' "/proc/$1/stat" 2>/dev/null | cut -d' ' -f1) || return 1
  [ -n "$st" ] && [ "$st" != Z ] && [ "$st" != X ]
}
stop_pid() { # NAME PID
  local pid=$2
  [ -n "$pid" ] && alive "$pid" || return 0
  kill "$pid" 2>/dev/null
  for _ in $(seq 100); do alive "$pid" || return 0; sleep 0.1; done
  echo "stop.sh: $1 ($pid) ignored SIGTERM for 10 s; killing it" >&2
  kill -9 "$pid" 2>/dev/null
  for _ in $(seq 50); do alive "$pid" || return 0; sleep 0.1; done
}
pid_of() { cat "$1" 2>/dev/null || true; }

# Jobs first: a job killed with its slurmd would be left for the next start to clean up.
if [ -f "$base/slurmctld.pid" ] && alive "$(pid_of "$base/slurmctld.pid")"; then
  jobs=$(squeue -h -o %A 2>/dev/null | sort -u)
  if [ -n "$jobs" ]; then
    # shellcheck disable=SC2086
    scancel $jobs 2>/dev/null
    for _ in $(seq 100); do [ -z "$(squeue -h -o %A 2>/dev/null)" ] && break; sleep 0.1; done
  fi
fi
stop_pid slurmd "$(pid_of "$base/slurmd.pid")"
stop_pid slurmctld "$(pid_of "$base/slurmctld.pid")"
if [ -f "$base/munged.ours" ]; then
  stop_pid munged "$(pid_of /run/munge/munged.pid)"
  rm -f "$base/munged.ours"
fi
echo "slurm stopped"
