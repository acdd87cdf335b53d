#!/bin/bash
# The manifest of a collect split into shards (scripts/slurm/collect.sbatch), once every shard
# is done: roadschool collect ... --merge, with the shards' options. It refuses (exit 2, nothing
# written) other options, a shard still running and a shard with episodes missing; run again on a
# merged dataset it does nothing.
#
#   sbatch --dependency=afterok:1234 scripts/slurm/collect-merge.sbatch scenarios/train.yaml data/train [collect options]
#
# Resources: one CPU, little memory, seconds.
#SBATCH --job-name=roadschool-collect-merge
#SBATCH --cpus-per-task=1
#SBATCH --mem=512M
#SBATCH --time=00:10:00
#SBATCH --open-mode=append
#SBATCH --output=slurm-%x-%j.out
##SBATCH --partition=cpu
##SBATCH --account=myproject
set -euo pipefail
(($# >= 2)) || { echo "usage: sbatch collect-merge.sbatch SUITE OUT [collect options]" >&2; exit 2; }
suite=$1 out=$2
shift 2
exec "${ROADSCHOOL:-build/roadschool}" collect --suite "$suite" --out "$out" --merge "$@"
