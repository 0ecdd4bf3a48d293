#!/usr/bin/env bash
# scripts/slurm/budvln.sbatch on a real, one-node Slurm cluster that this
# test starts on localhost: munged with a key of its own, slurmctld and
# slurmd from a generated slurm.conf (state, spool and logs in a temporary
# folder), then an sbatch job of the script (a learner and two actor
# processes on the node, discovery by unicast to the node's address) over a
# tiny generated dataset. It passes when the job completes with exit code 0
# and its run has its final checkpoint and evaluation; it fails, naming what
# did not work, otherwise. Everything it started is stopped on exit.
#
#   tests/slurm/one_node_job.sh BUDVLN_BINARY
#
# Needs root (munged, slurmd) and Debian's slurmctld, slurmd, slurm-client
# and munge (scripts/install-deps).
set -euo pipefail
bin=$(realpath "${1:?usage: one_node_job.sh BUDVLN_BINARY}")
repo=$(cd "$(dirname "$0")/../.." && pwd)
fail() {
  echo "slurm test: $*" >&2
  exit 1
}
[ "$(id -u)" -eq 0 ] || fail "needs root (munged and slurmd run as root here)"
for tool in munged slurmctld slurmd sbatch sinfo scontrol; do
  command -v "$tool" >/dev/null || fail "$tool not found (scripts/install-deps installs slurm)"
done
work=$(mktemp -d /tmp/budvln_slurm.XXXXXX)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  sleep 1
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT
chmod 755 "$work"

# munge: a key and a daemon of this test's own (its socket in $work).
mkdir -p "$work/munge"
chmod 755 "$work/munge"
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$work/munge/munge.key"
socket="$work/munge/munge.socket"
munged --force --key-file="$work/munge/munge.key" --socket="$socket" \
  --pid-file="$work/munge/munged.pid" --log-file="$work/munge/munged.log" \
  --seed-file="$work/munge/munge.seed" --foreground 2>"$work/munge/stderr" &
pids+=($!)

host=$(hostname -s)
port=$((17000 + $$ % 1000))
mkdir -p "$work/state" "$work/spool"
cat >"$work/slurm.conf" <<EOF
ClusterName=budvln-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
ReturnToService=2
SchedulerType=sched/backfill
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$work/slurm.conf"
slurmctld -D -i -f "$SLURM_CONF" >"$work/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" -N "$host" >"$work/slurmd.out" 2>&1 &
pids+=($!)
for _ in $(seq 1 60); do
  state=$(sinfo -h -N -o %T 2>/dev/null | head -n1 || true)
  [ "$state" = idle ] && break
  sleep 1
done
[ "${state:-}" = idle ] ||
  fail "the node did not become idle (state '${state:-none}'): $(tail -n 3 "$work/slurmctld.log" "$work/slurmd.log" 2>/dev/null | tr '\n' ' ')"

# A tiny dataset and run: pretraining and fine-tuning of a few updates.
"$bin" generate --preset tiny --quiet --out "$work/data" >/dev/null
cat >"$work/tiny.yaml" <<EOF
run: {root: $work/runs, seed: 5, threads: 1, log_level: info}
data: {dir: $work/data, generate_preset: '', eval_splits: [val_unseen]}
env: {scenes_dir: $work/data/scenes}
transport: {backend: dds, profile: loopback}
actors: {envs: 2, threads: 1, heartbeat_seconds: 0.2}
pretrain: {updates: 4, instructions_per_update: 4}
learner: {updates: 3, instructions_per_update: 4, group_size: 3}
EOF
cd "$work"
job=$(BUDVLN="$bin" BUDVLN_ACTORS_PER_NODE=2 sbatch --parsable --wait --nodes=1 \
  --ntasks-per-node=1 --cpus-per-task=1 --time=10 "$repo/scripts/slurm/budvln.sbatch" \
  "$work/tiny.yaml") || fail "the job failed: $(tail -n 5 "$work"/budvln-*.out 2>/dev/null | tr '\n' ' ')"
run="$work/runs/slurm-$job"
[ -f "$run/finetuned.ckpt" ] || fail "job $job completed but $run has no finetuned.ckpt"
ls "$run"/eval_*_val_unseen.jsonl >/dev/null 2>&1 || fail "job $job: $run has no evaluation"
# Both actor processes joined the learner over DDS (the learner's log is the
# job's output).
joined=$(grep -c " joined" "$work/budvln-$job.out" || true)
[ "$joined" -ge 2 ] || fail "job $job: $joined actor(s) joined the learner, expected 2"
echo "slurm test: job $job of a learner and 2 actors on one node completed; run $run finished"
