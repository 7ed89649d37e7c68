#!/usr/bin/env bash
# One shard of the objects per array task: aria2mesh build --shard i/n (objects by index % n).
#   sbatch --array=0-19 build.sbatch SCENES_DIR ASSETS_DIR
#SBATCH --job-name=aria2mesh-build
#SBATCH --cpus-per-task=4
#SBATCH --mem=16G
#SBATCH --time=01:00:00
set -euo pipefail
SCENES=$1 ASSETS=$2
aria2mesh build "$SCENES" -o "$ASSETS" --shard "${SLURM_ARRAY_TASK_ID}/${SLURM_ARRAY_TASK_COUNT}" \
    --workers "$SLURM_CPUS_PER_TASK"
