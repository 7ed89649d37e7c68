#!/usr/bin/env bash
# One shard of the processed recordings per array task, then (run.sh below) the merge.
#   sbatch --array=0-9 export.sbatch WORK_DIR DATASET_DIR
#SBATCH --job-name=aria2mano-export
#SBATCH --cpus-per-task=2
#SBATCH --mem=8G
#SBATCH --time=00:30:00
set -euo pipefail
WORK=$1 DATASET=$2
aria2mano export "$WORK" -o "$DATASET" --shard "${SLURM_ARRAY_TASK_ID}/${SLURM_ARRAY_TASK_COUNT}" \
    --workers "$SLURM_CPUS_PER_TASK"
