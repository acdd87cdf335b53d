#!/bin/bash
# One shard of an eval as a Slurm array task: roadschool eval --shard i/N --resume, writing
# OUT.shard<i>.json. A task that is requeued (scontrol requeue, preemption, a node that failed)
# or submitted again continues its file and redoes only the route it was in.
#
#   sbatch --array=0-15 scripts/slurm/eval.sbatch 16 scenarios/test.yaml idle results/test [eval options]
#
# scripts/slurm/submit-eval submits it and the merge after it (docs/cluster.md).
# Resources: one CPU a task (one route at a time; --cpus-per-task=K runs K workers). Memory: a
# shard (eval and its worker) peaked at 290 MB on the smoke suite, a worker at 160 MB
# (docs/cluster.md); 1G leaves room for bigger towns. Time: set --time to your shard of the suite.
#SBATCH --job-name=roadschool-eval
#SBATCH --cpus-per-task=1
#SBATCH --mem=1G
#SBATCH --time=04:00:00
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=slurm-%x-%A_%a.out
# your cluster: a partition and an account here (or SBATCH_PARTITION, SBATCH_ACCOUNT in the
# environment), and the modules the binary needs below
##SBATCH --partition=cpu
##SBATCH --account=myproject
set -euo pipefail
(($# >= 4)) || { echo "usage: sbatch --array=0-\$((N-1)) eval.sbatch N SUITE AGENT OUT [eval options]" >&2; exit 2; }
n=$1 suite=$2 agent=$3 out=$4
shift 4
i=${SLURM_ARRAY_TASK_ID:?submit it as an array job: sbatch --array=0-$((n - 1)) ...}
echo "eval shard $i/$n on $(hostname), restart ${SLURM_RESTART_COUNT:-0}, $(date -Is)"
# worker processes: the task's CPUs, unless the options say --jobs
jobs=(--jobs "${SLURM_CPUS_PER_TASK:-1}")
for a in "$@"; do [[ $a == --jobs* ]] && jobs=(); done
exec "${ROADSCHOOL:-build/roadschool}" eval --suite "$suite" --agent "$agent" --out "$out.shard$i.json" \
  --shard "$i/$n" --resume "${jobs[@]}" "$@"
