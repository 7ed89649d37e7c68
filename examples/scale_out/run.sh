#!/usr/bin/env bash
# The whole scale-out as Slurm jobs, each stage after the one it reads:
#   examples/scale_out/run.sh RECORDINGS_DIR WORK_DIR DATASET_DIR [PROCESS_TASKS] [EXPORT_TASKS]
# then review (aria2mano review WORK_DIR, or aria2mano approve) before the export is meant to be
# final: export takes approved recordings only unless --include-pending.
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
RECORDINGS=$1 WORK=$2 DATASET=$3 N_PROCESS=${4:-100} N_EXPORT=${5:-10}
process=$(sbatch --parsable --array=0-$((N_PROCESS - 1)) "$HERE/process.sbatch" "$RECORDINGS" "$WORK")
export_=$(sbatch --parsable --dependency=afterok:$process --array=0-$((N_EXPORT - 1)) \
    "$HERE/export.sbatch" "$WORK" "$DATASET")
sbatch --dependency=afterok:$export_ --job-name=aria2mano-merge --wrap \
    "aria2mano export '$WORK' -o '$DATASET' --merge"
