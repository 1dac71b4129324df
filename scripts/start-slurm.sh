#!/bin/bash
# Start munge and a one-node Slurm (slurmctld + slurmd, Debian bookworm's 22.05) as root
# without systemd or cgroups, for `calsim run DIR --executor slurm` and its CI test.
#
#   SLURM_BASE=/var/tmp/calsim-slurm scripts/start-slurm.sh     # start (installs packages if missing)
#   scripts/start-slurm.sh --stop                               # stop the daemons it started, by PID
#
# State, spool, logs and PID files live in $SLURM_BASE (default /var/tmp/calsim-slurm).
# Writes /etc/slurm/slurm.conf for this host (CPUs and memory measured here).
# Pitfalls handled: munged must run as the munge user; /run/munge must exist;
# batch_sched_delay=0 (otherwise ~3 s per submission); MailProg=/bin/true; MinJobAge=3600
# keeps finished jobs visible to squeue/scontrol (there is no accounting for sacct).
set -euo pipefail
BASE=${SLURM_BASE:-/var/tmp/calsim-slurm}

stop_pid() { # stop one daemon by its recorded PID and wait for it to go
  local f=$1
  [ -s "$f" ] || return 0
  local pid; pid=$(cat "$f")
  if kill "$pid" 2>/dev/null; then
    for _ in $(seq 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
  fi
  rm -f "$f"
}

if [ "${1:-}" = "--stop" ]; then
  stop_pid "$BASE/slurmd.bgpid"
  stop_pid "$BASE/slurmctld.bgpid"
  stop_pid "$BASE/munged.started.pid"
  exit 0
fi

if [ "$(id -u)" != 0 ]; then
  echo "start-slurm.sh: must run as root (it starts munged, slurmctld and slurmd)" >&2
  exit 2
fi

if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v sbatch >/dev/null || ! command -v munged >/dev/null; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q
  apt-get install -y -q --no-install-recommends slurmctld slurmd slurm-client munge
fi

# A cluster that is already up (started earlier, or by someone else) is used as it is.
if [ -s /etc/slurm/slurm.conf ] && timeout 20 scontrol ping 2>/dev/null | grep -q UP \
   && [ "$(sinfo -h -o %T 2>/dev/null | head -1)" = idle ]; then
  sinfo
  echo "slurm already up"
  exit 0
fi

H=$(hostname -s)
MEM=$(free -m | awk '/^Mem:/{print $2}')
NCPU=$(nproc)
mkdir -p "$BASE"/{state,spool,log}
# A host name that does not resolve would stop slurmd from finding slurmctld.
getent hosts "$H" >/dev/null || echo "127.0.0.1 $H" >> /etc/hosts

# --- munge (the Debian postinst creates the key; make one if it is missing) ---
if [ ! -s /etc/munge/munge.key ]; then
  dd if=/dev/urandom of=/etc/munge/munge.key bs=1 count=1024 status=none
  chown munge:munge /etc/munge/munge.key; chmod 0400 /etc/munge/munge.key
fi
install -d -o munge -g munge -m 0755 /run/munge
if ! munge -n >/dev/null 2>&1; then
  runuser -u munge -- /usr/sbin/munged          # daemonizes; pid in /run/munge/munged.pid
  for _ in $(seq 50); do munge -n >/dev/null 2>&1 && break; sleep 0.1; done
  cp /run/munge/munged.pid "$BASE/munged.started.pid"   # only a munged we started is ours to stop
fi

# --- slurm.conf ---
mkdir -p /etc/slurm
cat > /etc/slurm/slurm.conf <<CONF
ClusterName=ci
SlurmctldHost=$H
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
ReturnToService=2
MailProg=/bin/true
MinJobAge=3600
SchedulerParameters=batch_sched_delay=0
StateSaveLocation=$BASE/state
SlurmdSpoolDir=$BASE/spool
SlurmctldPidFile=$BASE/slurmctld.pid
SlurmdPidFile=$BASE/slurmd.pid
SlurmctldLogFile=$BASE/log/slurmctld.log
SlurmdLogFile=$BASE/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/filetxt
JobCompLoc=$BASE/log/jobcomp.txt
NodeName=$H CPUs=$NCPU RealMemory=$MEM State=UNKNOWN
# A finite time limit, far above what any test's task asks for (seconds to minutes), so that
# calsim's check of [slurm] time against the partition's limit has one to refuse against.
PartitionName=debug Nodes=$H Default=YES MaxTime=1-00:00:00 State=UP
CONF

alive() { [ -s "$1" ] && kill -0 "$(cat "$1")" 2>/dev/null; }

# --- daemons (foreground mode, backgrounded here; PIDs recorded for --stop) ---
if ! alive "$BASE/slurmctld.bgpid"; then
  nohup /usr/sbin/slurmctld -D >"$BASE/log/slurmctld.stdout" 2>&1 &
  echo $! > "$BASE/slurmctld.bgpid"
fi
for _ in $(seq 100); do
  alive "$BASE/slurmctld.bgpid" || { echo "slurmctld died; see $BASE/log/slurmctld.log" >&2; exit 1; }
  scontrol ping 2>/dev/null | grep -q UP && break; sleep 0.1
done
if ! alive "$BASE/slurmd.bgpid"; then
  nohup /usr/sbin/slurmd -D >"$BASE/log/slurmd.stdout" 2>&1 &
  echo $! > "$BASE/slurmd.bgpid"
fi
for _ in $(seq 300); do
  alive "$BASE/slurmd.bgpid" || { echo "slurmd died; see $BASE/log/slurmd.log" >&2; exit 1; }
  st=$(sinfo -h -n "$H" -o %T 2>/dev/null || true)
  [ "$st" = idle ] && break; sleep 0.1
done
sinfo
echo "slurm up: slurmctld=$(cat "$BASE/slurmctld.bgpid") slurmd=$(cat "$BASE/slurmd.bgpid") (stop: scripts/start-slurm.sh --stop)"
