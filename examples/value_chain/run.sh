#!/usr/bin/env bash
# The value chain end to end, resumable at every step (each tool skips what it finished):
#
#   benchmark world -> the pipeline oracle (grasps recovered from recordings of the benchmark's
#   objects) -> training world (disjoint objects) -> aria2mano process/approve/export
#   -> hug train --config small (validated on the bench's val split, best kept)
#   -> hug bench on val and test (model and heuristic, K = 16 diversity, ablations)
#   -> OUT/results.md and OUT/plots/ (report.py)
#
#   examples/value_chain/run.sh [OUT] [SIZE]     OUT defaults to runs/value_chain,
#                                                SIZE to experiment (tiny: the smallest run)
#   environment: WORKERS (2), STEPS (the small config's 2000), BENCH_EVERY (500), WORLD (reuse
#   an existing benchmark world of the same SIZE), TRAIN_RECORDINGS (recordings per training
#   object; the preset's), TRAIN_PER_CELL (distinct training objects per category x size cell;
#   the preset's 4), ABLATIONS ("no_3d_loss"; any of no_crop, no_painting, no_3d_loss,
#   points_only, rgb_only; "" for none), DRAWS (1: noise draws of the best-of-16 rows, averaged;
#   one draw moves by 8-10 points on the experiment benchmark's 30 test views), PAIRS (a synthetic
#   pairs dataset, pairs.sh's OUT/pairs, trained on with the human grasps: hug train --data
#   DATASET --data PAIRS; the run refuses to start without the human dataset)
#
# Steps log to OUT/logs/<step>.log; OUT/timings.tsv has the wall time of each step run.
set -euo pipefail
OUT=${1:-runs/value_chain}
SIZE=${2:-experiment}
HERE=$(cd "$(dirname "$0")" && pwd)
GEN="$HERE/../synthetic_world/generate.py"
WORKERS=${WORKERS:-2}
STEPS=${STEPS:-}           # training steps (default: the small config's)
BENCH_EVERY=${BENCH_EVERY:-500}  # steps between validations on the bench's val split
ABLATIONS=${ABLATIONS-no_3d_loss}  # the paper's ablations to train on the small config (each a full run)
TRAIN_RECORDINGS=${TRAIN_RECORDINGS:-}  # recordings per training object (default: the preset's)
TRAIN_PER_CELL=${TRAIN_PER_CELL:-}  # training objects per category x size cell (default: the preset's)
DRAWS=${DRAWS:-1}          # noise draws of the best-of-16 rows (hug bench --draws)
mkdir -p "$OUT/logs" "$OUT/oracle"
OUT=$(cd "$OUT" && pwd)
# WORLD=<folder>: use an existing benchmark world (made with the same SIZE) instead of making one.
if [ -n "${WORLD:-}" ] && [ ! -e "$OUT/world" ]; then ln -s "$(cd "$WORLD" && pwd)" "$OUT/world"; fi

step() {  # step NAME COMMAND...: run, log, time; exit code 1 of aria2mano process (some
          # recordings rejected, none failed) lets the chain go on with the rest
    local name=$1; shift
    echo "[$(date +%H:%M:%S)] $name"
    local t0=$SECONDS code=0
    "$@" > "$OUT/logs/$name.log" 2>&1 || code=$?
    if [ "$code" -ne 0 ] && ! { [ "$code" -eq 1 ] && [[ $name == process_* ]]; }; then
        echo "step $name failed (exit $code), see $OUT/logs/$name.log" >&2; tail -3 "$OUT/logs/$name.log" >&2; exit 1
    fi
    [ "$code" -eq 0 ] || grep -h "^warning" "$OUT/logs/$name.log" >&2 || true
    printf '%s\t%s\n' "$name" $((SECONDS - t0)) >> "$OUT/timings.tsv"
}

step world python "$GEN" -o "$OUT/world" --preset "$SIZE" --workers "$WORKERS"
# The splits the benchmark has (the --tiny one has no test objects).
SPLITS=$(python -c "import json, sys; d = json.load(open(sys.argv[1])); print(' '.join(s for s in ('val', 'test') if any(o['split'] == s for o in d['objects'])))" "$OUT/world/bench/bench.json")

approve() {  # approve the recordings the pipeline finished (the rejected ones say why in status.json)
    local finished=()
    for w in "$1"/*/; do [ -f "$w/mano_fit/fit.grasps.npz" ] && finished+=("${w%/}"); done
    if [ ${#finished[@]} -eq 0 ]; then echo "no recording in $1 was processed to the end" >&2; return 1; fi
    aria2mano approve "${finished[@]}"
}

# The pipeline oracle: grasps recovered from recordings of the benchmark's own objects.
step process_bench aria2mano process "$OUT"/world/recordings/* --work "$OUT/bench_work" \
    --prompts "$OUT/world/prompts" --workers "$WORKERS"
step approve_bench approve "$OUT/bench_work"
step recovered aria2mano grasps "$OUT/bench_work" -o "$OUT/oracle/recovered.grasps.npz"
step true_grasps python "$HERE/true_grasps.py" "$OUT/world" -o "$OUT/oracle/true.grasps.npz"
for kind in recovered true; do
    for split in $SPLITS; do
        [ -f "$OUT/results/oracle_${kind}_$split/results.json" ] || step "oracle_${kind}_$split" aria2mesh bench eval \
            --bench "$OUT/world/bench" --split "$split" --grasps "$OUT/oracle/$kind.grasps.npz" \
            -o "$OUT/results/oracle_${kind}_$split" --workers "$WORKERS"
    done
done

step train_world python "$GEN" -o "$OUT/train_world" --preset "$SIZE" --train-for "$OUT/world" --workers "$WORKERS" \
    ${TRAIN_RECORDINGS:+--recordings "$TRAIN_RECORDINGS"} ${TRAIN_PER_CELL:+--per-cell "$TRAIN_PER_CELL"}

# Training data: the training world's recordings through the real pipeline only.
step process_train aria2mano process "$OUT"/train_world/recordings/* --work "$OUT/train_work" \
    --prompts "$OUT/train_world/prompts" --workers "$WORKERS"
step approve_train approve "$OUT/train_work"
step export_train aria2mano export "$OUT/train_work" -o "$OUT/dataset" --workers "$WORKERS"

# Training, validated on the benchmark's val split; resumes from RUN/last.
RESUME=(); [ -d "$OUT/run/last" ] && RESUME=(--resume)
step train hug train --data "$OUT/dataset" ${PAIRS:+--data "$PAIRS"} --require-source recordings \
    -o "$OUT/run" --config small ${STEPS:+--steps "$STEPS"} --bench "$OUT/world/bench" --bench-every "$BENCH_EVERY" "${RESUME[@]}"

# Scoring: the best checkpoint and the heuristic, same views, clicks and protocol.
for split in $SPLITS; do
    [ -f "$OUT/results/model_$split/results.json" ] || step "bench_model_$split" hug bench \
        --bench "$OUT/world/bench" --checkpoint "$OUT/run/best" --split "$split" -k 4 -o "$OUT/results/model_$split"
    [ -f "$OUT/results/heuristic_$split/results.json" ] || step "bench_heuristic_$split" hug bench \
        --bench "$OUT/world/bench" --method heuristic --split "$split" -k 4 -o "$OUT/results/heuristic_$split"
    # The grasp a robot would execute: the best of 16 by the geometric ranking.
    [ -f "$OUT/results/model_keep1_$split/results.json" ] || step "bench_model_keep1_$split" hug bench \
        --bench "$OUT/world/bench" --checkpoint "$OUT/run/best" --split "$split" -k 16 --keep 1 \
        --draws "$DRAWS" -o "$OUT/results/model_keep1_$split"
    [ -f "$OUT/results/heuristic_keep1_$split/results.json" ] || step "bench_heuristic_keep1_$split" hug bench \
        --bench "$OUT/world/bench" --method heuristic --split "$split" -k 16 --keep 1 \
        --draws "$DRAWS" -o "$OUT/results/heuristic_keep1_$split"
done
# K = 16 samples per view of the last split (test): how diverse they are.
LAST=${SPLITS##* }
[ -f "$OUT/results/model_${LAST}_k16/results.json" ] || step "bench_model_${LAST}_k16" hug bench \
    --bench "$OUT/world/bench" --checkpoint "$OUT/run/best" --split "$LAST" -k 16 -o "$OUT/results/model_${LAST}_k16"
step diversity python "$HERE/diversity.py" "$OUT/results/model_${LAST}_k16" --bench "$OUT/world/bench"

# Ablations: the same data and step budget, the paper's configs put on the small base.
for ablation in $ABLATIONS; do
    RESUME=(); [ -d "$OUT/ablations/$ablation/last" ] && RESUME=(--resume)
    step "train_$ablation" hug train --data "$OUT/dataset" -o "$OUT/ablations/$ablation" --config "$ablation" \
        --base small ${STEPS:+--steps "$STEPS"} --bench "$OUT/world/bench" --bench-every "$BENCH_EVERY" "${RESUME[@]}"
    for split in $SPLITS; do
        [ -f "$OUT/results/${ablation}_$split/results.json" ] || step "bench_${ablation}_$split" hug bench \
            --bench "$OUT/world/bench" --checkpoint "$OUT/ablations/$ablation/best" --split "$split" -k 4 \
            -o "$OUT/results/${ablation}_$split"
        # The grasp it would execute, as for the model: the best of 16 by the ranking.
        [ -f "$OUT/results/${ablation}_keep1_$split/results.json" ] || step "bench_${ablation}_keep1_$split" hug bench \
            --bench "$OUT/world/bench" --checkpoint "$OUT/ablations/$ablation/best" --split "$split" -k 16 --keep 1 \
            --draws "$DRAWS" -o "$OUT/results/${ablation}_keep1_$split"
    done
done

step report python "$HERE/report.py" "$OUT"
echo "done: $OUT (results.md, plots/)"
