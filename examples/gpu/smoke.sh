#!/usr/bin/env bash
# The paper's model on one GPU, in at most 10 minutes: training samples/s and peak memory of every
# config (the default config's DINOv2 randomly initialised: the timing does not depend on the
# values), then, with DINOv2 weights and a dataset, 200 real training steps of --config default.
#
#   examples/gpu/smoke.sh [OUT] [DATA...]      OUT defaults to out/gpu_smoke
#   environment: HUG_DINOV2 (the DINOv2-B/14-reg4 weights; without it the real training is
#   skipped), BATCH (per-GPU batch, 64), STEPS (200)
#
# Writes OUT/model_cuda.{json,md} (packages/hug/benchmarks/bench_model.py) and, when it trains,
# OUT/run/ (log.csv has the step times) and OUT/train.md (samples/s of the run).
set -euo pipefail
OUT=${1:-out/gpu_smoke}
shift || true
BATCH=${BATCH:-64}
STEPS=${STEPS:-200}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
mkdir -p "$OUT"
python -c "import torch, sys; sys.exit(0 if torch.cuda.is_available() else 'smoke.sh: no CUDA device')"
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader | tee "$OUT/gpu.txt"
[ -f "$OUT/hand.npz" ] || aria2mano hand export -o "$OUT/hand.npz"
timeout 420 python "$ROOT/packages/hug/benchmarks/bench_model.py" "$OUT/hand.npz" --device cuda \
    --train-batch "$BATCH" --repeats 5 --out "$OUT"
if [ -z "${HUG_DINOV2:-}" ] || [ "$#" -eq 0 ]; then
    echo "no HUG_DINOV2 or no DATA: the real training run is skipped"
    exit 0
fi
data=()
for d in "$@"; do data+=(--data "$d"); done
start=$SECONDS
timeout 300 hug train "${data[@]}" -o "$OUT/run" --config default --dinov2 "$HUG_DINOV2" \
    --steps "$STEPS" --batch "$BATCH" --warmup 20 --workers 8 --save-every "$STEPS"
seconds=$((SECONDS - start))
printf '| run | steps | batch | wall s | samples/s (with start-up) |\n|---|---:|---:|---:|---:|\n' > "$OUT/train.md"
printf '| hug train --config default | %s | %s | %s | %s |\n' "$STEPS" "$BATCH" "$seconds" \
    "$(python -c "print(round($STEPS * $BATCH / max($seconds, 1), 1))")" >> "$OUT/train.md"
cat "$OUT/train.md"
