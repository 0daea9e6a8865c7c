#!/usr/bin/env bash
# Brings up a one-node Slurm cluster on this machine, for the tests of the
# job scripts beside this one: Debian's slurmctld, slurmd, slurm-client and
# munge (installed when missing), a minimal /etc/slurm/slurm.conf for
# `hostname -s` with `nproc` CPUs, then munged (as the munge user),
# slurmctld and slurmd, started directly (no systemd needed: it runs in a
# container). Waits until `sinfo` shows the node idle.
#
# Idempotent: what is installed, configured or running already is kept, so
# running it twice is harmless. Needs root (or sudo -n) and Debian/Ubuntu.
#
#   scripts/slurm/local-cluster.sh        # then: sbatch, squeue, sinfo work
set -euo pipefail

as_root=""
[ "$(id -u)" -eq 0 ] || as_root="sudo -n"
log() { echo "local-cluster: $* (at ${SECONDS}s)"; }

if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null \
    || ! command -v sbatch >/dev/null || ! command -v munged >/dev/null; then
    log "installing slurmctld slurmd slurm-client munge"
    $as_root apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $as_root apt-get install -y -qq --no-install-recommends \
        slurmctld slurmd slurm-client munge >/dev/null
fi

# munge: a key (the package makes one; made here if it did not), then the
# daemon as the munge user.
if [ ! -s /etc/munge/munge.key ]; then
    $as_root mungekey --create --keyfile=/etc/munge/munge.key
    $as_root chown munge:munge /etc/munge/munge.key
    $as_root chmod 0400 /etc/munge/munge.key
fi
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
    log "starting munged"
    $as_root install -d -o munge -g munge -m 0755 /run/munge
    $as_root install -d -o munge -g munge -m 0700 /var/lib/munge /var/log/munge
    $as_root runuser -u munge -- /usr/sbin/munged
    for _ in $(seq 50); do
        munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break
        sleep 0.1
    done
    munge -n | unmunge >/dev/null
fi

host=$(hostname -s)
cpus=$(nproc)
conf=$(cat <<CONF
# A one-node cluster for the tests (scripts/slurm/local-cluster.sh).
ClusterName=affmetrics
SlurmctldHost=${host}(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
SlurmdTimeout=30
InactiveLimit=0
KillWait=5
MinJobAge=30
NodeName=${host} NodeAddr=127.0.0.1 CPUs=${cpus} State=UNKNOWN
PartitionName=debug Nodes=${host} Default=YES MaxTime=INFINITE State=UP OverSubscribe=NO
CONF
)
changed=0
if [ "$(cat /etc/slurm/slurm.conf 2>/dev/null)" != "$conf" ]; then
    log "writing /etc/slurm/slurm.conf (${host}, ${cpus} CPUs)"
    $as_root install -d /etc/slurm /var/spool/slurmctld /var/spool/slurmd /var/log/slurm
    printf '%s\n' "$conf" | $as_root tee /etc/slurm/slurm.conf >/dev/null
    changed=1
fi

running() { [ -s "$1" ] && kill -0 "$(cat "$1")" 2>/dev/null; }
if ! running /run/slurmctld.pid; then
    log "starting slurmctld"
    $as_root install -d /var/spool/slurmctld /var/log/slurm
    $as_root /usr/sbin/slurmctld
    changed=0
fi
if ! running /run/slurmd.pid; then
    log "starting slurmd"
    $as_root install -d /var/spool/slurmd /var/log/slurm
    $as_root /usr/sbin/slurmd
    changed=0
fi
if [ "$changed" -eq 1 ]; then
    $as_root scontrol reconfigure
fi

# Wait for the node: idle (or mixed/allocated by a job already running).
state=""
for _ in $(seq 300); do
    state=$(sinfo -h -N -n "$host" -o '%t' 2>/dev/null | head -n 1)
    case "$state" in
        idle | mix | alloc) break ;;
        down* | drain* | drng*)
            $as_root scontrol update nodename="$host" state=resume 2>/dev/null || true ;;
    esac
    sleep 0.2
done
case "$state" in
    idle | mix | alloc) log "node ${host} is ${state}" ;;
    *)
        echo "local-cluster: the node ${host} did not come up (state: ${state:-none}); logs in /var/log/slurm" >&2
        tail -n 20 /var/log/slurm/slurmctld.log /var/log/slurm/slurmd.log >&2 || true
        exit 1
        ;;
esac
