#!/bin/bash
# One shard of a collect as a Slurm array task: roadschool collect --shard i/N --resume, every
# shard writing its episodes into the one dataset folder OUT (a shared file system). A requeued
# task keeps its finished episodes; a second job of the same shard, or a shard of another N or
# other options, is refused (exit 2) and writes nothing.
#
#   sbatch --array=0-7 scripts/slurm/collect.sbatch 8 scenarios/train.yaml data/train [collect options]
#
# scripts/slurm/submit-collect submits it and the merge (collect --merge) after it.
# Resources: one CPU a task (one episode at a time; --cpus-per-task=K runs K workers). Memory: a
# collect worker peaked at 210 MB on a full smoke episode (docs/cluster.md); 1G leaves room.
#SBATCH --job-name=roadschool-collect
#SBATCH --cpus-per-task=1
#SBATCH --mem=1G
#SBATCH --time=04:00:00
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=slurm-%x-%A_%a.out
##SBATCH --partition=cpu
##SBATCH --account=myproject
set -euo pipefail
(($# >= 3)) || { echo "usage: sbatch --array=0-\$((N-1)) collect.sbatch N SUITE OUT [collect options]" >&2; exit 2; }
n=$1 suite=$2 out=$3
shift 3
i=${SLURM_ARRAY_TASK_ID:?submit it as an array job: sbatch --array=0-$((n - 1)) ...}
echo "collect shard $i/$n on $(hostname), restart ${SLURM_RESTART_COUNT:-0}, $(date -Is)"
# worker processes: the task's CPUs, unless the options say --jobs
jobs=(--jobs "${SLURM_CPUS_PER_TASK:-1}")
for a in "$@"; do [[ $a == --jobs* ]] && jobs=(); done
exec "${ROADSCHOOL:-build/roadschool}" collect --suite "$suite" --out "$out" --shard "$i/$n" --resume \
  "${jobs[@]}" "$@"
