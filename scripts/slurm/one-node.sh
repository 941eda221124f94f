#!/usr/bin/env bash
# Starts a one-node Slurm on this machine (Debian's slurm-wlm and munge, as root) for CI's test
# of the job array (tests/sweep.rs): slurmctld and slurmd on localhost, one partition with the
# machine's cores, no accounting, no cgroups. Does nothing where `sinfo` already answers; never
# overwrites an existing /etc/slurm/slurm.conf. Prints SKIP and exits 0 where it cannot.
set -uo pipefail
skip() { echo "SKIP: one-node Slurm: $*"; exit 0; }
if sinfo -h >/dev/null 2>&1; then echo "Slurm already answers"; exit 0; fi
[ "$(id -u)" = 0 ] || skip "not root"
for b in slurmctld slurmd munged sbatch; do
  command -v "$b" >/dev/null || skip "no $b (apt-get install slurm-wlm)"
done
host=$(hostname -s)
cpus=$(nproc)
conf=/etc/slurm/slurm.conf
if [ ! -e "$conf" ]; then
  mkdir -p /etc/slurm
  cat >"$conf" <<CONF
# Written by aerovdc's scripts/slurm/one-node.sh: a one-node Slurm for CI.
ClusterName=aerovdc-ci
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
ReturnToService=2
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=ci Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
fi
mkdir -p /var/spool/slurmctld /var/spool/slurmd /var/log/slurm /run/munge
if ! pgrep -x munged >/dev/null; then
  if [ ! -s /etc/munge/munge.key ]; then
    mkdir -p /etc/munge
    dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 2>/dev/null
  fi
  chown -R munge:munge /etc/munge /run/munge /var/lib/munge /var/log/munge 2>/dev/null
  chmod 400 /etc/munge/munge.key
  su -s /bin/sh munge -c munged 2>/dev/null || munged --force || skip "munged does not start"
fi
pgrep -x slurmctld >/dev/null || slurmctld || skip "slurmctld does not start"
pgrep -x slurmd >/dev/null || slurmd || skip "slurmd does not start"
for _ in $(seq 1 30); do
  if sinfo -h -o %T 2>/dev/null | grep -qE '^(idle|mixed|allocated)'; then
    echo "one-node Slurm up: $(sinfo -h -o '%P %D %C %T')"
    exit 0
  fi
  sleep 1
done
skip "the node did not come up: $(sinfo -h 2>&1 | head -3)"
