#!/bin/bash
# A training job: roadschool train with the given options, on as many torch threads as the job
# has CPUs. scripts/slurm/submit-dagger runs each DAgger round's retraining with it.
#
#   sbatch scripts/slurm/train.sbatch --method bc --data data/train --out models/bc.pt
#
# Resources: 2 CPUs (libtorch threads; --cpus-per-task=K gives K). Memory: training reads the
# dataset into memory, about 111 KB a frame at full resolution (8.8 GB for 79,333 frames); the
# shipped students peaked at 11.5-18.5 GB (docs/students.md): scale --mem to your data.
#SBATCH --job-name=roadschool-train
#SBATCH --cpus-per-task=2
#SBATCH --mem=20G
#SBATCH --time=12:00:00
#SBATCH --open-mode=append
#SBATCH --output=slurm-%x-%j.out
##SBATCH --partition=cpu
##SBATCH --account=myproject
set -euo pipefail
exec "${ROADSCHOOL:-build/roadschool}" train "$@" --threads "${SLURM_CPUS_PER_TASK:-2}"
