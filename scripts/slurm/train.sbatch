#!/bin/bash
# A training job: roadschool train with the given options, on as many torch threads as the job
# has CPUs. scripts/slurm/submit-dagger runs each DAgger round's retraining with it.
#
#   sbatch scripts/slurm/train.sbatch --method bc --data data/train --out models/bc.pt
#
# Resources: 2 CPUs (libtorch threads), memory: the dataset is read into memory (about 55 kB a
# frame: 1 GB for 18 000 frames) plus about 1 GB.
#SBATCH --job-name=roadschool-train
#SBATCH --cpus-per-task=2
#SBATCH --mem=4G
#SBATCH --time=12:00:00
#SBATCH --open-mode=append
#SBATCH --output=slurm-%x-%j.out
##SBATCH --partition=cpu
##SBATCH --account=myproject
set -euo pipefail
exec "${ROADSCHOOL:-build/roadschool}" train "$@" --threads "${SLURM_CPUS_PER_TASK:-2}"
