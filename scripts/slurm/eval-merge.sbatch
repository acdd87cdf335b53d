#!/bin/bash
# The merge of an eval's N shards (scripts/slurm/eval.sbatch) into OUT.json, the file one eval
# process writes. Submitted after the shards with --dependency=afterok:<their array job>; it
# refuses shards of other runs or the same shard twice (exit 2), and a missing shard makes an
# OUT.json marked Started and exit 3.
#
#   sbatch --dependency=afterok:1234 scripts/slurm/eval-merge.sbatch 16 results/test
#
# Resources: one CPU, little memory, seconds.
#SBATCH --job-name=roadschool-merge
#SBATCH --cpus-per-task=1
#SBATCH --mem=512M
#SBATCH --time=00:10:00
#SBATCH --open-mode=append
#SBATCH --output=slurm-%x-%j.out
##SBATCH --partition=cpu
##SBATCH --account=myproject
set -euo pipefail
(($# == 2)) || { echo "usage: sbatch eval-merge.sbatch N OUT" >&2; exit 2; }
n=$1 out=$2
files=()
for ((i = 0; i < n; i++)); do files+=("$out.shard$i.json"); done
exec "${ROADSCHOOL:-build/roadschool}" merge "${files[@]}" --out "$out.json"
