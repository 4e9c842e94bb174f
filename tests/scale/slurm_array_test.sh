#!/usr/bin/env bash
# A single-node Slurm on this machine (private munged, slurmctld, slurmd, all as root, state in a
# temporary folder), a two-task job array submitted through tools/slurm/submit over two tiny
# synth scenes, and checks of both datasets. The daemons are stopped whatever happens.
#   slurm_array_test.sh ADF_BINARY SOURCE_DIR WORK_DIR
# Exit 77 (ctest SKIP_RETURN_CODE) when not root or Slurm / munge is not installed.
set -euo pipefail
adf="$1"
src="$2"
work="$3"

skip() { echo "SKIPPED: $*"; exit 77; }
[ "$(id -u)" -eq 0 ] || skip "the single-node Slurm test runs its daemons as root (running as uid $(id -u))"
for tool in munged slurmctld slurmd sbatch squeue sinfo scontrol; do
  command -v "$tool" >/dev/null || skip "$tool is not installed (tools/install-deps --test installs slurm and munge)"
done

rm -rf "$work"
mkdir -p "$work"/{state,spool,log,munge}
work="$(cd "$work" && pwd)"
pids=()
cleanup() {
  local status=$?
  # scancel may fail when slurmctld is already gone: the daemons are killed below anyway.
  [ -n "${job:-}" ] && scancel "$job" 2>/dev/null || true
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do kill "${pids[$i]}" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
  done
  if [ "$status" -ne 0 ] && [ "$status" -ne 77 ]; then
    echo "---- logs (exit status $status) ----"
    tail -n 30 "$work"/log/*.log "$work"/root/slurm/*.log "$work"/root/*/log.txt 2>/dev/null || true
  fi
  exit "$status"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }

# munge with its own key and socket, so a system munged (if any) is left alone.
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 0400 "$work/munge/munge.key"
chmod 0711 "$work/munge"  # munged wants the socket's folder searchable by all
socket="$work/munge/munge.socket"
munged --foreground --force --socket="$socket" --key-file="$work/munge/munge.key" \
  --pid-file="$work/munge/munged.pid" --seed-file="$work/munge/munged.seed" \
  --log-file="$work/log/munged.log" >>"$work/log/munged.out" 2>&1 &
pids+=($!)

host="$(hostname -s)"
mem_mb=$(awk '/^MemTotal:/ { print int($2 / 1024 * 0.9) }' /proc/meminfo)
export SLURM_CONF="$work/slurm.conf"
cat >"$SLURM_CONF" <<CONF
ClusterName=adftest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$(free_port)
SlurmdPort=$(free_port)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
SchedulerType=sched/backfill
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
SlurmdTimeout=60
InactiveLimit=0
KillWait=5
NodeName=$host NodeAddr=127.0.0.1 CPUs=2 RealMemory=$mem_mb State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF

for _ in $(seq 50); do [ -S "$socket" ] && break; sleep 0.1; done
[ -S "$socket" ] || { echo "munged did not start"; exit 1; }
slurmctld -D -i -f "$SLURM_CONF" >>"$work/log/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" >>"$work/log/slurmd.out" 2>&1 &
pids+=($!)

state=""
for _ in $(seq 60); do
  state="$(sinfo -h -N -o %t 2>/dev/null | head -n 1 || true)"
  [ "$state" = "idle" ] && break
  sleep 0.5
done
[ "$state" = "idle" ] || { echo "the node did not come up (state '$state')"; exit 1; }
echo "slurm: node $host idle"

# Two tiny synth scenes, listed with a comment and a blank line.
"$adf" synth "$work/scenes/alpha" --views 8 --width 64 --height 48 --samples 1 --seed 1 >/dev/null
"$adf" synth "$work/scenes/beta" --views 8 --width 64 --height 48 --samples 1 --seed 2 >/dev/null
printf '# two tiny synth scenes\n%s\n\n%s\n' "$work/scenes/alpha" "$work/scenes/beta" >"$work/scenes.txt"

export ADF="$adf"
job="$("$src/tools/slurm/submit" --sbatch --cpus-per-task=1 --sbatch --mem=1G --sbatch --time=00:05:00 \
  "$work/scenes.txt" "$work/root" --steps 30 --batch-samples 8192 --mesh-resolution 32 --mesh-threshold 1 --mesh-no-color \
  --pairs 2 --jobs 1)"
job="${job%%;*}"
echo "slurm: submitted array job $job"

deadline=$((SECONDS + 150))
while [ -n "$(squeue -h -j "$job" -o %i 2>/dev/null)" ]; do
  [ "$SECONDS" -lt "$deadline" ] || { echo "the array job did not finish in 150 s"; squeue -j "$job"; exit 1; }
  sleep 1
done
echo "slurm: array job $job finished"

fail() { echo "FAILED: $*"; exit 1; }
for task in 0 1; do
  log="$work/root/slurm/${job}_${task}.log"
  [ -f "$log" ] || fail "no log of task $task ($log)"
  grep -q "task $task/2" "$log" || fail "task $task did not run as shard $task/2: $(cat "$log")"
  [ -f "$work/root/summary-shard-$task-of-2.json" ] || fail "no summary of shard $task"
done
for name in alpha beta; do
  d="$work/root/$name"
  [ -f "$d/DONE" ] || fail "$name: no DONE marker"
  [ -f "$d/dataset/manifest.json" ] || fail "$name: no manifest.json"
  n=$(python3 -c 'import json,sys; print(len(json.load(open(sys.argv[1]))["pairs"]))' "$d/dataset/manifest.json")
  [ "$n" -eq 2 ] || fail "$name: manifest lists $n pairs, expected 2"
  for sub in image_2 flow_occ masks depth; do
    [ "$(find "$d/dataset/$sub" -type f | wc -l)" -gt 0 ] || fail "$name: dataset/$sub is empty"
  done
done
grep -q '"alpha"' "$work/root/summary-shard-0-of-2.json" || fail "shard 0 did not run alpha (list index 0)"
grep -q '"beta"' "$work/root/summary-shard-1-of-2.json" || fail "shard 1 did not run beta (list index 1)"
echo "slurm: both datasets complete"
