#!/usr/bin/env bash
# A blendgen batch on a Ray cluster started inside a Slurm allocation: Ray's head on the first node,
# a Ray worker on every other node, then `blendgen batch --cluster auto` from the head node.
#
#     sbatch examples/slurm_ray.sbatch recipes/batch.yaml 1000 /shared/datasets/drones
#
# Every node must see the repository's .venv (blendgen and the same bpy wheel) and the output root at
# the same path: a shared file system (NFS, Lustre, GPFS, ...). blendgen checks each unit's files from
# the head node when the unit ends; a unit whose files it cannot see fails with one line saying so.
#SBATCH --job-name=blendgen
#SBATCH --nodes=2
#SBATCH --ntasks-per-node=1
#SBATCH --cpus-per-task=16
#SBATCH --gpus-per-node=4
#SBATCH --time=24:00:00
set -euo pipefail

BATCH=${1:?batch recipe}
COUNT=${2:?number of sequences}
OUTPUT=${3:?output root on the shared file system}
REPO=${REPO:-$SLURM_SUBMIT_DIR}
source "$REPO/.venv/bin/activate"

nodes=($(scontrol show hostnames "$SLURM_JOB_NODELIST"))
head=${nodes[0]}
port=6379
address=$(srun --nodes=1 --ntasks=1 -w "$head" hostname --ip-address | awk '{print $1}'):$port

# Ray's head and its workers run as long-lived job steps, in the background
srun --nodes=1 --ntasks=1 -w "$head" \
    ray start --head --port=$port --num-cpus="$SLURM_CPUS_PER_TASK" --num-gpus="${SLURM_GPUS_ON_NODE:-0}" --block &
sleep 10
for node in "${nodes[@]:1}"; do
    srun --nodes=1 --ntasks=1 -w "$node" \
        ray start --address="$address" --num-cpus="$SLURM_CPUS_PER_TASK" --num-gpus="${SLURM_GPUS_ON_NODE:-0}" --block &
done
sleep 10

# One render per GPU on GPU recipes (render.device: gpu); on CPU recipes, give each render several
# cores (--cpus-per-unit). Rerunning this script after a time-out or a crash resumes the batch.
srun --overlap --nodes=1 --ntasks=1 -w "$head" \
    blendgen batch "$BATCH" --count "$COUNT" -o "$OUTPUT" --cluster "$address" --cpus-per-unit 4
