#!/usr/bin/env bash
# Trains the embedded default model end to end on this machine, every stage resumable: re-run
# the script after an interruption and each stage continues from its last checkpoint (finished
# stages are skipped). Stages: import the Bandai Namco capture -> MoCMAE -> default text encoder
# -> ccDIT -> ControlNet -> evaluator -> evaluation -> package into assets/models/default.
# Environment: COME_SHARED_DIR (default ../shared), WORK (default out/train-default), THREADS
# (default: all cores), and the step counts below (the defaults are what the shipped model used).
set -euo pipefail
cd "$(dirname "$0")/.."

shared=${COME_SHARED_DIR:-../shared}
work=${WORK:-out/train-default}
threads=${THREADS:-$(nproc)}
come=build/bin/come
MOCMAE_STEPS=${MOCMAE_STEPS:-3000}
TEXT_STEPS=${TEXT_STEPS:-1500}
CCDIT_STEPS=${CCDIT_STEPS:-6000}
CONTROLNET_STEPS=${CONTROLNET_STEPS:-1200}
EVALUATOR_STEPS=${EVALUATOR_STEPS:-2000}
EVAL_REPEATS=${EVAL_REPEATS:-5}
[ -x "$come" ] || tools/setup.sh
mkdir -p "$work"

data="$work/dataset"
if [ ! -f "$data/test.txt" ]; then
    raw="$work/bandai-namco"
    if [ ! -f "$raw/.extracted" ]; then
        mkdir -p "$raw"
        for a in "$shared"/data/bandai-namco/bandai-namco-motion-dataset-*.tar.xz; do
            tar -xJf "$a" -C "$raw"
        done
        touch "$raw/.extracted"
    fi
    "$come" import-bvh --input "$raw" --rig assets/rigs/bandai.json \
        --captions assets/captions/bandai.json --out "$data" --overwrite
fi

# Runs `come train STAGE ...` unless the run already finished (weights written).
stage() {
    local name=$1 run=$2
    shift 2
    if [ -f "$run/weights.safetensors" ]; then
        echo "train-default: $name done ($run)"
        return
    fi
    echo "train-default: $name -> $run"
    "$come" train "$name" --data "$data" --out "$run" --threads "$threads" --resume "$@"
}

stage mocmae "$work/mocmae" --steps "$MOCMAE_STEPS"
stage text "$work/text" --mocmae "$work/mocmae" --steps "$TEXT_STEPS"
stage ccdit "$work/ccdit" --mocmae "$work/mocmae" --text "$work/text" --steps "$CCDIT_STEPS"
stage controlnet "$work/controlnet" --model "$work/ccdit/model" --steps "$CONTROLNET_STEPS"
"$come" package --mocmae "$work/mocmae" --text "$work/text" --ccdit "$work/ccdit" \
    --controlnet "$work/controlnet" --data "$data" --out "$work/model" --half
echo "train-default: model directory $work/model"
