#!/usr/bin/env bash
# Retrains the text-conditioned stages of a packaged model on the pretrained sentence encoder
# (all-MiniLM-L6-v2, fetched by tools/setup.sh), every stage resumable: the model's MoCMAE is
# kept (latent space and decoder unchanged), a new ccDIT is trained with captions balanced by
# content, packaged as shipped (float16), a new ControlNet is trained against it, and the result
# is packaged (ControlNet int8) with the example prompts of tools/train/configs, then evaluated
# with the shipped evaluator and the prompt suite (INSTALL=1: into assets/models/default).
# About 45 min for the ccDIT and 10 min for the ControlNet on both cores here; the model card's
# "Open-vocabulary retrain" section has what it measured. TEXT_ENCODER=sentence
# tools/train_default.sh trains the same recipe from scratch.
# Environment: BASE_MODEL (default assets/models/default), and those of tools/train/pipeline.sh.
set -euo pipefail
cd "$(dirname "$0")/.."

source tools/train/pipeline.sh  # the dataset import and stage()
base=${BASE_MODEL:-assets/models/default}
encoder=assets/models/sentence-encoder
[ -f "$encoder/model.safetensors" ] || python3 tools/text/fetch_sentence_encoder.py "$encoder"

stage ccdit "$work/ccdit-sentence" --mocmae "$base" --text "$encoder" \
    --config $configs/sentence_ccdit.json
[ -f "$work/model-sentence-noctl/model.json" ] ||
    "$come" package --mocmae "$base" --text "$encoder" --ccdit "$work/ccdit-sentence" \
        --data "$data" --out "$work/model-sentence-noctl" --half
stage controlnet "$work/controlnet-sentence" --model "$work/model-sentence-noctl" \
    --config $configs/sentence_controlnet.json
model="$work/model-sentence"
"$come" package --base-model "$work/model-sentence-noctl" --controlnet "$work/controlnet-sentence" \
    --example-prompts $configs/example_prompts.json --out "$model" --int8-controlnet

reports="$work/reports-sentence"
mkdir -p "$reports"
"$come" eval --model "$model" --data "$data" --evaluator assets/evaluator \
    --repeats "$EVAL_REPEATS" --mm-captions 30 --threads "$threads" \
    --out "$reports/t2m.md" --json "$reports/t2m.json"
"$come" eval --model "$model" --data "$data" --evaluator assets/evaluator \
    --repeats "$EVAL_REPEATS" --mm-captions 0 --threads "$threads" \
    --synonyms assets/eval/synonyms.json --out "$reports/t2m_synonyms.md" \
    --json "$reports/t2m_synonyms.json"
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
