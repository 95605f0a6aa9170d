#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, for testing sbatch scripts (experiments/slurm/).
#
# Usage (as root; Debian/Ubuntu with apt-get):
#   tools/slurm_local.sh [start]   install slurm-wlm + munge if missing, write /etc/slurm/slurm.conf,
#                                  start munged, slurmctld, slurmd; wait until the node is idle
#   tools/slurm_local.sh stop      stop the daemons this script started
#   tools/slurm_local.sh status    show daemons, sinfo and squeue
#   tools/slurm_local.sh selftest  start, then run a 4-task job array of 1-CPU tasks and check
#                                  that tasks ran concurrently and each saw its ID/COUNT
#
# Safe to run again: installs, keys and config are only (re)made when missing or different, and
# running daemons are left alone (restarted only if slurm.conf changed). No systemd needed: the
# daemons are started directly and tracked by pid files under /run/slurm-local.
#
# The cluster: node `hostname -s` (NodeAddr 127.0.0.1), CPUs = nproc, RealMemory from free,
# partition `local` (default), select/cons_tres + CR_Core (so 1-CPU tasks share the node),
# proctrack/linuxproc + task/none (no cgroup plugins: containers and VMs often lack a usable
# cgroup hierarchy), no accounting (no slurmdbd; use squeue/scontrol, not sacct).
# State: /var/spool/slurm-local, logs: /var/log/slurm-local, pids: /run/slurm-local.
#
# Environment: SLURM_LOCAL_TIMEOUT (seconds to wait for daemons/node, default 60),
# SLURM_LOCAL_FORCE=1 to overwrite an /etc/slurm/slurm.conf not written by this script.
set -euo pipefail

CONF_DIR=/etc/slurm
CONF=$CONF_DIR/slurm.conf
MARKER="# written by srdqn tools/slurm_local.sh"
SPOOL=/var/spool/slurm-local
LOGDIR=/var/log/slurm-local
RUNDIR=/run/slurm-local
MUNGE_RUN=/run/munge
MUNGE_KEY=/etc/munge/munge.key
TIMEOUT=${SLURM_LOCAL_TIMEOUT:-60}
NODE=$(hostname -s)
export SLURM_CONF=$CONF

log() { printf 'slurm_local: %s\n' "$*" >&2; }
die() { log "error: $*"; exit 1; }

need_root() {
  [ "$(id -u)" -eq 0 ] || die "must run as root (installs packages and starts system daemons)"
}

# wait_for SECONDS DESCRIPTION COMMAND...: poll COMMAND every 0.2 s until it succeeds.
wait_for() {
  local secs=$1 what=$2
  shift 2
  local deadline=$((SECONDS + secs))
  until "$@" >/dev/null 2>&1; do
    if [ "$SECONDS" -ge "$deadline" ]; then
      log "timed out after ${secs}s waiting for $what"
      return 1
    fi
    sleep 0.2
  done
}

pid_alive() { # pid_alive PIDFILE
  [ -s "$1" ] && kill -0 "$(cat "$1")" 2>/dev/null
}

install_packages() {
  local missing=()
  command -v munged >/dev/null 2>&1 || missing+=(munge)
  { command -v slurmctld && command -v slurmd && command -v sbatch; } >/dev/null 2>&1 \
    || missing+=(slurm-wlm)
  [ ${#missing[@]} -eq 0 ] && return 0
  command -v apt-get >/dev/null 2>&1 || die "missing ${missing[*]} and no apt-get to install them"
  log "installing ${missing[*]} (apt-get)"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  # The packages' maintainer scripts try to start the services; with no init system running
  # that fails harmlessly (or starts munged, which start_munge then reuses).
  apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null
}

setup_munge() {
  getent passwd munge >/dev/null || die "no munge user (is the munge package installed?)"
  install -d -o munge -g munge -m 0700 /etc/munge /var/lib/munge /var/log/munge
  install -d -o munge -g munge -m 0755 "$MUNGE_RUN"
  if [ ! -s "$MUNGE_KEY" ]; then
    log "creating $MUNGE_KEY"
    if command -v mungekey >/dev/null 2>&1; then
      mungekey --create --keyfile="$MUNGE_KEY"
    else
      dd if=/dev/urandom of="$MUNGE_KEY" bs=1 count=1024 status=none
    fi
  fi
  # munged refuses keys readable by others or not owned by its user.
  chown munge:munge "$MUNGE_KEY"
  chmod 0400 "$MUNGE_KEY"
}

munge_works() { munge -n -t 10 | unmunge >/dev/null; }

start_munge() {
  if munge_works 2>/dev/null; then
    return 0
  fi
  if pid_alive "$MUNGE_RUN/munged.pid"; then
    die "munged is running (pid $(cat "$MUNGE_RUN/munged.pid")) but credentials fail; see /var/log/munge/munged.log"
  fi
  log "starting munged"
  rm -f "$MUNGE_RUN/munge.socket.2" "$MUNGE_RUN/munge.socket.2.lock"
  # As the munge user (as root, munged works but warns; the key and dirs belong to munge).
  runuser -u munge -- /usr/sbin/munged
  touch "$RUNDIR/munged.ours"
  wait_for "$TIMEOUT" "munged" munge_works || die "munged does not answer; see /var/log/munge/munged.log"
}

node_resources() {
  CPUS=$(nproc)
  MEM=$(free -m | awk '/^Mem:/ {print $2}')
  # slurmd -C is what slurmd will report; never configure more memory than it sees.
  local c
  c=$(slurmd -C 2>/dev/null | sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p' | head -n1 || true)
  if [ -n "$c" ] && [ "$c" -lt "$MEM" ]; then MEM=$c; fi
  [ -n "$MEM" ] && [ "$MEM" -gt 0 ] || MEM=1
}

write_conf() {
  node_resources
  local tmp
  tmp=$(mktemp)
  cat >"$tmp" <<EOF
$MARKER ($NODE, $CPUS CPUs, ${MEM} MB)
# One-node test cluster; see the script's header. Regenerated on every start.
ClusterName=local
SlurmctldHost=$NODE(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=6817
SlurmdPort=6818
AuthType=auth/munge
CredType=cred/munge
MpiDefault=none
# No cgroups: track processes through /proc, no task binding.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
# No accounting daemon.
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
# Cores are the consumable: two 1-CPU tasks run at once on a 2-CPU node. Memory is not
# scheduled (CR_Core, not CR_Core_Memory), so jobs need no --mem.
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
# Trust this file over what slurmd detects (containers report host memory or odd topologies):
# the node is never drained for "low" resources.
SlurmdParameters=config_overrides
ReturnToService=2
StateSaveLocation=$SPOOL/ctld
SlurmdSpoolDir=$SPOOL/d
SlurmctldPidFile=$RUNDIR/slurmctld.pid
SlurmdPidFile=$RUNDIR/slurmd.pid
SlurmctldLogFile=$LOGDIR/slurmctld.log
SlurmdLogFile=$LOGDIR/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
MailProg=/bin/true
# Finished jobs stay visible to squeue/scontrol for 5 minutes.
MinJobAge=300
KillWait=10
InactiveLimit=0
Waittime=0
NodeName=$NODE NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=$MEM State=UNKNOWN
PartitionName=local Nodes=$NODE Default=YES MaxTime=INFINITE State=UP OverSubscribe=NO
EOF
  CONF_CHANGED=0
  if [ -e "$CONF" ] && ! grep -qF "$MARKER" "$CONF" && [ "${SLURM_LOCAL_FORCE:-}" != 1 ]; then
    rm -f "$tmp"
    die "$CONF exists and was not written by this script (set SLURM_LOCAL_FORCE=1 to replace it)"
  fi
  if ! cmp -s "$tmp" "$CONF"; then
    install -d -m 0755 "$CONF_DIR"
    install -m 0644 "$tmp" "$CONF"
    CONF_CHANGED=1
    log "wrote $CONF (node $NODE, CPUs=$CPUS, RealMemory=$MEM)"
  fi
  rm -f "$tmp"
}

ctld_up() { scontrol ping 2>/dev/null | grep -q 'is UP'; }

node_state() { sinfo -h -N -n "$NODE" -o '%t' 2>/dev/null | head -n1; }

node_idle() {
  case "$(node_state)" in
    idle | mix | alloc) return 0 ;;
    *) return 1 ;;
  esac
}

stop_pidfile() { # stop_pidfile NAME PIDFILE
  local name=$1 pf=$2 pid
  pid_alive "$pf" || { rm -f "$pf"; return 0; }
  pid=$(cat "$pf")
  log "stopping $name (pid $pid)"
  kill -TERM "$pid" 2>/dev/null || true
  local deadline=$((SECONDS + 20))
  while kill -0 "$pid" 2>/dev/null; do
    if [ "$SECONDS" -ge "$deadline" ]; then
      log "$name did not exit; killing pid $pid"
      kill -KILL "$pid" 2>/dev/null || true
      break
    fi
    sleep 0.2
  done
  rm -f "$pf"
}

start() {
  need_root
  install_packages
  install -d -m 0755 "$RUNDIR" "$LOGDIR" "$SPOOL" "$SPOOL/ctld" "$SPOOL/d"
  setup_munge
  start_munge
  write_conf
  if [ "$CONF_CHANGED" = 1 ]; then
    # New node/partition definitions need fresh daemons.
    stop_pidfile slurmd "$RUNDIR/slurmd.pid"
    stop_pidfile slurmctld "$RUNDIR/slurmctld.pid"
  fi
  if ! pid_alive "$RUNDIR/slurmctld.pid"; then
    log "starting slurmctld"
    /usr/sbin/slurmctld -f "$CONF"
  fi
  wait_for "$TIMEOUT" "slurmctld" ctld_up \
    || { tail -n 20 "$LOGDIR/slurmctld.log" >&2 || true; die "slurmctld is not up"; }
  if ! pid_alive "$RUNDIR/slurmd.pid"; then
    log "starting slurmd"
    /usr/sbin/slurmd -f "$CONF" -N "$NODE"
  fi
  # Wait for the node to register and be idle. A node left DRAIN/DOWN by an earlier life of the
  # cluster (state is kept in StateSaveLocation) is put back in service once it responds.
  local deadline=$((SECONDS + TIMEOUT)) st resumed=0
  until node_idle; do
    st=$(node_state)
    case "$st" in
      drain | drng | down | fail | failg)
        if [ "$resumed" = 0 ]; then
          log "node $NODE is '$st'; resuming it"
          scontrol update NodeName="$NODE" State=RESUME || true
          resumed=1
        fi
        ;;
    esac
    if [ "$SECONDS" -ge "$deadline" ]; then
      sinfo -N -l >&2 || true
      scontrol show node "$NODE" >&2 || true
      tail -n 20 "$LOGDIR/slurmd.log" >&2 || true
      die "node $NODE is not idle after ${TIMEOUT}s (state '$st')"
    fi
    sleep 0.2
  done
  log "cluster up: $(sinfo -h -o '%P %a %D %t %C' | head -n1) (partition avail nodes state CPUs A/I/O/T)"
}

stop() {
  need_root
  stop_pidfile slurmd "$RUNDIR/slurmd.pid"
  stop_pidfile slurmctld "$RUNDIR/slurmctld.pid"
  if [ -e "$RUNDIR/munged.ours" ]; then
    stop_pidfile munged "$MUNGE_RUN/munged.pid"
    rm -f "$RUNDIR/munged.ours"
  fi
}

status() {
  local d
  for d in slurmctld slurmd; do
    if pid_alive "$RUNDIR/$d.pid"; then echo "$d: running (pid $(cat "$RUNDIR/$d.pid"))"; else echo "$d: stopped"; fi
  done
  if munge_works 2>/dev/null; then echo "munged: running"; else echo "munged: not answering"; fi
  sinfo 2>/dev/null || true
  squeue 2>/dev/null || true
}

selftest() {
  start
  local dir
  dir=$(mktemp -d /tmp/slurm_selftest.XXXXXX)
  # shellcheck disable=SC2064 # expand $dir now: it is local to this function
  trap "rm -rf $(printf '%q' "$dir")" EXIT
  cat >"$dir/task.sh" <<'EOF'
#!/bin/bash
set -euo pipefail
start=$(date +%s.%N)
sleep 3
end=$(date +%s.%N)
echo "$SLURM_ARRAY_TASK_ID $SLURM_ARRAY_TASK_COUNT $start $end $(hostname -s) $SLURM_CPUS_PER_TASK" \
  >"$SELFTEST_DIR/task$SLURM_ARRAY_TASK_ID"
EOF
  chmod +x "$dir/task.sh"
  local job
  job=$(SELFTEST_DIR=$dir sbatch --parsable --array=0-3 --cpus-per-task=1 --job-name=selftest \
    --chdir="$dir" --output="$dir/%A_%a.log" --export=ALL "$dir/task.sh")
  job=${job%%;*}
  log "submitted array job $job (4 tasks x 3 s, 1 CPU each)"
  local deadline=$((SECONDS + 60)) maxrun=0 n
  while [ -n "$(squeue -h --jobs="$job" -o %i 2>/dev/null)" ]; do
    n=$(squeue -h --jobs="$job" -t RUNNING -o %i 2>/dev/null | wc -l)
    [ "$n" -gt "$maxrun" ] && maxrun=$n
    [ "$SECONDS" -lt "$deadline" ] || { scancel "$job" || true; die "selftest job $job did not finish in 60 s"; }
    sleep 0.2
  done
  local i fail=0
  echo "task count start end node cpus_per_task"
  for i in 0 1 2 3; do
    if [ -s "$dir/task$i" ]; then
      awk '{printf "%s %s %.2f %.2f %s %s\n", $1, $2, $3, $4, $5, $6}' "$dir/task$i"
    else
      echo "task $i: no output"; cat "$dir/${job}_$i.log" 2>/dev/null || true; fail=1
    fi
  done
  [ "$fail" = 0 ] || die "selftest: some tasks did not run"
  # Most tasks whose [start, end] intervals overlap at one instant.
  local overlap
  overlap=$(cat "$dir"/task? | awk '{print $3, 1; print $4, -1}' | sort -g -k1,1 -k2,2n \
    | awk '{c += $2; if (c > m) m = c} END {print m}')
  awk -v n="$(nproc)" -v o="$overlap" -v q="$maxrun" 'BEGIN {
    printf "max concurrent tasks: %d (from task times), %d (seen RUNNING in squeue); node CPUs: %d\n", o, q, n }'
  if ! awk '{ if ($1 != NR - 1 || $2 != 4) exit 1 }' <(cat "$dir"/task0 "$dir"/task1 "$dir"/task2 "$dir"/task3); then
    die "selftest: SLURM_ARRAY_TASK_ID/COUNT wrong"
  fi
  local want=2
  [ "$(nproc)" -ge 2 ] || want=1
  [ "$overlap" -ge "$want" ] || die "selftest: tasks did not run $want at a time"
  echo "selftest OK: job $job, 4 array tasks, $overlap at a time"
}

case "${1:-start}" in
  start) start ;;
  stop) stop ;;
  status) status ;;
  selftest) selftest ;;
  *) echo "usage: $0 [start|stop|status|selftest]" >&2; exit 2 ;;
esac
