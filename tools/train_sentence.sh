#!/usr/bin/env bash
# The open-vocabulary model, every stage resumable: the shipped model's MoCMAE (its decoder
# fine-tuned; the latent space unchanged) kept, a new ccDIT conditioned on the pretrained
# sentence encoder (all-MiniLM-L6-v2, fetched by tools/setup.sh) with class-balanced sampling by
# content, a new ControlNet against it, packaged (ControlNet int8), then the card's evaluations
# with the shipped evaluator and the prompt suite (INSTALL=1: into assets/models/default).
# About 80 min of training on one thread here (ccDIT 2,000 x 32, ControlNet 900 x 16).
# Environment: BASE_MODEL (default assets/models/default), and those of tools/train/pipeline.sh.
set -euo pipefail
cd "$(dirname "$0")/.."

source tools/train/pipeline.sh  # the dataset import and stage()
base=${BASE_MODEL:-assets/models/default}
encoder=assets/models/sentence-encoder
[ -f "$encoder/model.safetensors" ] || python3 tools/text/fetch_sentence_encoder.py "$encoder"

stage ccdit "$work/ccdit-sentence" --mocmae "$base" --text "$encoder" \
    --config $configs/sentence_ccdit.json
stage controlnet "$work/controlnet-sentence" --model "$work/ccdit-sentence/model" \
    --config $configs/sentence_controlnet.json
"$come" package --base-model "$work/ccdit-sentence/model" --controlnet "$work/controlnet-sentence" \
    --out "$work/model-sentence" --int8-controlnet
model="$work/model-sentence"

reports="$work/reports-sentence"
mkdir -p "$reports"
"$come" eval --model "$model" --data "$data" --evaluator assets/evaluator \
    --repeats "$EVAL_REPEATS" --mm-captions 30 --threads "$threads" \
    --out "$reports/t2m.md" --json "$reports/t2m.json"
for mode in dense sparse end; do
    "$come" eval --model "$model" --data "$data" --evaluator assets/evaluator \
        --control "$mode" --threads "$threads" --out "$reports/control_$mode.md" \
        --json "$reports/control_$mode.json"
done
"$come" eval-prompts --model "$model" --suite assets/eval/prompt_suite.json --data "$data" \
    --seeds 8 --threads "$threads" --out "$reports/prompts.md" --json "$reports/prompts.json"
echo "train-sentence: reports in $reports"

if [ "${INSTALL:-0}" = 1 ]; then
    rm -rf assets/models/default.new && cp -r "$model" assets/models/default.new
    cp assets/models/default/MODEL_CARD.md assets/models/default.new/MODEL_CARD.md
    rm -rf assets/models/default && mv assets/models/default.new assets/models/default
    echo "train-sentence: installed assets/models/default (its sentence_encoder/ is git-ignored;"
    echo "  tools/setup.sh fetches it on other machines)"
fi
