#!/usr/bin/env bash
# The synthetic-pairs recipe, resumable at every step (each tool skips what it finished):
#
#   benchmark world (no recordings) -> training world of other objects with their physics-
#   verified grasps (no recordings) -> aria2mesh bench pairs (rendered views x those grasps)
#   -> hug train, one run per config in parallel (validated on the bench's val split, best kept)
#   -> hug bench on val and test: every sample (-k 10, the paper's count) and the executed grasp
#      (-k 16 --keep 1 --verify), the heuristic measured the same way -> OUT/summary.md
#
#   examples/value_chain/pairs.sh [OUT]       OUT defaults to runs/pairs
#   environment: WORKERS (2), WORLD (reuse a benchmark world made with --preset experiment),
#   PER_CELL (training objects per category x size cell, 6), ORACLE (verified grasps per
#   training object, 20), VIEWS (rendered views per training scene, 16), CONFIGS
#   ("shape_percentiles_gravity_click_groups", the shipped model's; several are trained side by
#   side with one thread each, e.g. "rgb_only points_1k"), STEPS and BATCH (the config's own:
#   10000 of 256 for the shipped config, 2000 of 8 for the small base), BENCH_EVERY (2500),
#   SUBSETS (object counts of the nested subsets, "10,20,45"), SCALING (the config trained
#   again on each subset for the data-scaling figure, scored per sample; default the first of
#   CONFIGS; "" for none), SCALING_STEPS (its steps on every subset; default STEPS)
#
# Steps log to OUT/logs/<step>.log; OUT/timings.tsv has the wall time of each step run.
set -euo pipefail
OUT=${1:-runs/pairs}
HERE=$(cd "$(dirname "$0")" && pwd)
GEN="$HERE/../synthetic_world/generate.py"
WORKERS=${WORKERS:-2}
PER_CELL=${PER_CELL:-6}
ORACLE=${ORACLE:-20}
VIEWS=${VIEWS:-16}
CONFIGS=${CONFIGS:-shape_percentiles_gravity_click_groups}
SUBSETS=${SUBSETS-10,20,45}
SCALING=${SCALING-${CONFIGS%% *}}
STEPS=${STEPS:-}
BATCH=${BATCH:-}
SCALING_STEPS=${SCALING_STEPS:-$STEPS}
BENCH_EVERY=${BENCH_EVERY:-2500}
export MUJOCO_GL=${MUJOCO_GL:-egl}
mkdir -p "$OUT/logs" "$OUT/results"
OUT=$(cd "$OUT" && pwd)
if [ -n "${WORLD:-}" ] && [ ! -e "$OUT/world" ]; then ln -s "$(cd "$WORLD" && pwd)" "$OUT/world"; fi

step() {  # step NAME COMMAND...: run, log, time
    local name=$1; shift
    echo "[$(date +%H:%M:%S)] $name"
    local t0=$SECONDS
    if ! "$@" > "$OUT/logs/$name.log" 2>&1; then
        echo "step $name failed, see $OUT/logs/$name.log" >&2; tail -3 "$OUT/logs/$name.log" >&2; exit 1
    fi
    printf '%s\t%s\n' "$name" $((SECONDS - t0)) >> "$OUT/timings.tsv"
}

step world python "$GEN" -o "$OUT/world" --preset experiment --recordings 0 --workers "$WORKERS"
step train_world python "$GEN" -o "$OUT/train_world" --preset experiment --train-for "$OUT/world" \
    --recordings 0 --per-cell "$PER_CELL" --oracle-count "$ORACLE" --workers "$WORKERS"
[ -f "$OUT/pairs/dataset.json" ] || step pairs aria2mesh bench pairs --bench "$OUT/train_world/grasps" \
    -o "$OUT/pairs" --views "$VIEWS" --subsets "$SUBSETS" --workers "$WORKERS"

# Training: one run per config, side by side, one thread each (two threads per run on a shared
# 2-core machine are slower, docs/benchmarks.md); each resumes from RUN/last.
train() {  # train CONFIG RUN [SUBSET [STEPS]]
    local config=$1 run=$2 resume=() subset=() budget=() steps=${4:-$STEPS}
    [ -d "$run/last" ] && resume=(--resume)
    [ -n "${3:-}" ] && subset=(--subset "$3")
    [ -n "$steps" ] && budget+=(--steps "$steps")
    [ -n "$BATCH" ] && budget+=(--batch "$BATCH")
    OMP_NUM_THREADS=1 hug train --data "$OUT/pairs" -o "$run" --config "$config" --base small \
        "${budget[@]}" --workers 1 --bench "$OUT/world/bench" \
        --bench-every "$BENCH_EVERY" "${subset[@]}" "${resume[@]}"
}
trained() { [ -f "$1/last/model.safetensors" ] && [ -f "$1/weights_rank0.sha256" ]; }
pids=()
for config in $CONFIGS; do
    trained "$OUT/runs/$config" || { step "train_$config" train "$config" "$OUT/runs/$config" & pids+=($!); }
done
for pid in "${pids[@]}"; do wait "$pid"; done

# Scoring: every sample (K = 10) and the executed grasp (best of 16, ranked and verified on the
# observed object), model and heuristic alike, val and test.
score() {  # score NAME METHOD_ARGS...
    local name=$1; shift
    for split in val test; do
        [ -f "$OUT/results/${name}_k10_$split/results.json" ] || step "bench_${name}_k10_$split" \
            hug bench --bench "$OUT/world/bench" "$@" --split "$split" -k 10 -o "$OUT/results/${name}_k10_$split"
        [ -f "$OUT/results/${name}_verified_$split/results.json" ] || step "bench_${name}_verified_$split" \
            hug bench --bench "$OUT/world/bench" "$@" --split "$split" -k 16 --keep 1 --verify \
            --workers "$WORKERS" -o "$OUT/results/${name}_verified_$split"
    done
}
score heuristic --method heuristic
for config in $CONFIGS; do score "$config" --checkpoint "$OUT/runs/$config/best"; done

# Data scaling: the SCALING config on each nested subset of objects, two at a time, scored
# per sample; the full set is its run above.
if [ -n "$SCALING" ] && [ -n "$SUBSETS" ]; then
    pids=()
    for n in ${SUBSETS//,/ }; do
        run="$OUT/runs/${SCALING}_${n}obj"
        trained "$run" || { step "train_${SCALING}_${n}obj" train "$SCALING" "$run" "${n}obj" "$SCALING_STEPS" & pids+=($!); }
        if [ ${#pids[@]} -eq 2 ]; then for pid in "${pids[@]}"; do wait "$pid"; done; pids=(); fi
    done
    for pid in "${pids[@]}"; do wait "$pid"; done
    for n in ${SUBSETS//,/ }; do
        for split in val test; do
            name="${SCALING}_${n}obj_k10_$split"
            [ -f "$OUT/results/$name/results.json" ] || step "bench_$name" hug bench --bench "$OUT/world/bench" \
                --checkpoint "$OUT/runs/${SCALING}_${n}obj/best" --split "$split" -k 10 -o "$OUT/results/$name"
        done
    done
fi
step summary python "$HERE/pairs_summary.py" "$OUT"
echo "done: $OUT/summary.md"
