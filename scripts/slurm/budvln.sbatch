#!/usr/bin/env bash
# A budvln run on a Slurm allocation: the learner on the first node, actor
# processes on every node of the allocation (the first one included when it
# has cores to spare), discovery by unicast to the allocation's nodes
# (transport.initial_peers; no multicast needed between nodes), the DDS
# domain from the job id so that jobs sharing nodes never hear each other, and
# the run named after the job. docs/distributed.md, "Slurm", explains it.
#
#   sbatch --nodes=3 --ntasks-per-node=1 --cpus-per-task=16 \
#       scripts/slurm/budvln.sbatch configs/quickstart.yaml [--set key=value ...]
#
# Environment: BUDVLN (the binary; default build/release/budvln),
# BUDVLN_ACTORS_PER_NODE (actor processes per node; default 1),
# BUDVLN_ACTOR_ENVS (env copies per actor; default: actors.envs).
# Resubmitting the same script with --dependency=afternotok:<job> and
# BUDVLN_RESUME=<job> continues that job's run (--resume).
#SBATCH --job-name=budvln
#SBATCH --output=budvln-%j.out
set -euo pipefail
config=${1:?usage: sbatch scripts/slurm/budvln.sbatch CONFIG [--set key=value ...]}
shift
bin=${BUDVLN:-build/release/budvln}
per_node=${BUDVLN_ACTORS_PER_NODE:-1}
job=${BUDVLN_RESUME:-${SLURM_JOB_ID:?not inside a Slurm job}}
run_name=slurm-$job
# One DDS domain per job (1..232): two jobs on one node stay apart.
domain=$((1 + job % 232))
nodes=$(scontrol show hostnames "$SLURM_JOB_NODELIST")
learner_node=$(head -n1 <<<"$nodes")
# Every node's address, for unicast discovery.
peers=$(for n in $nodes; do getent ahostsv4 "$n" | awk 'NR == 1 {print $1}'; done | paste -sd, -)
common=(--config "$config" --set "run.name=$run_name" --set "transport.domain_id=$domain"
        --set "transport.initial_peers=[$peers]" "$@")
resume=()
[ -n "${BUDVLN_RESUME:-}" ] && resume=(--resume)

echo "budvln on Slurm: job $SLURM_JOB_ID, run $run_name, domain $domain, learner on $learner_node,"
echo "  nodes: $(paste -sd' ' <<<"$nodes"), $per_node actor(s) per node"
srun --nodes=1 --ntasks=1 --nodelist="$learner_node" --cpus-per-task="${SLURM_CPUS_PER_TASK:-1}" \
  "$bin" learner "${common[@]}" "${resume[@]}" &
learner=$!
envs=()
[ -n "${BUDVLN_ACTOR_ENVS:-}" ] && envs=(--envs "$BUDVLN_ACTOR_ENVS")
for n in $nodes; do
  for ((i = 0; i < per_node; i++)); do
    srun --nodes=1 --ntasks=1 --nodelist="$n" --overlap \
      "$bin" actor "${common[@]}" --set "actors.join=$run_name" "${envs[@]}" &
  done
done
# The learner ends the run (its stop command ends the actors); its status is
# the job's.
wait "$learner"
status=$?
wait || true
exit "$status"
