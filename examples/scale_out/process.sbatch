#!/usr/bin/env bash
# One shard of the recordings per array task: aria2mano process --shard i/n.
#   sbatch --array=0-99 process.sbatch RECORDINGS_DIR WORK_DIR
#SBATCH --job-name=aria2mano-process
#SBATCH --cpus-per-task=4
#SBATCH --mem=16G
#SBATCH --time=01:00:00
set -euo pipefail
RECORDINGS=$1 WORK=$2
SHARD="${SLURM_ARRAY_TASK_ID}/${SLURM_ARRAY_TASK_COUNT}"
# Exit 1 (some recordings rejected, none failed) is a normal end for a shard.
aria2mano process "$RECORDINGS"/* --work "$WORK" --shard "$SHARD" --workers "$SLURM_CPUS_PER_TASK" || [ $? -eq 1 ]
