#!/usr/bin/env bash
# Trains the embedded default model end to end on this machine, every stage resumable: re-run
# the script after an interruption and each stage continues from its last checkpoint (finished
# stages are skipped). Stages: import the Bandai Namco capture -> MoCMAE -> (word text encoder)
# -> ccDIT -> MoCMAE decoder fine-tune -> ControlNet -> evaluator -> package -> the few-step
# student distilled from the packaged model (sampler lcm) -> evaluation (INSTALL=1: into
# assets/models/default and assets/evaluator).
# Environment: COME_SHARED_DIR (default ../shared), WORK (default out/train-default), THREADS
# (default: all cores), TEXT_ENCODER: "word" (default: the embedded word-vocabulary encoder,
# trained here as its own stage, as the shipped model), "sentence" (the pretrained
# all-MiniLM-L6-v2 that tools/setup.sh fetches, frozen, with captions balanced by content) or
# "hybrid" (both side by side, captions augmented with synonyms): the model card's
# open-vocabulary retrains. Sizes and step counts: tools/train/configs/*.json.
set -euo pipefail
cd "$(dirname "$0")/.."

source tools/train/pipeline.sh  # the dataset import and stage()

stage mocmae "$work/mocmae" --config $configs/default_mocmae.json
case "${TEXT_ENCODER:-word}" in
    word)
        text="$work/text" recipe=default ccdit_config=default_ccdit.json
        stage text "$text" --mocmae "$work/mocmae" --config $configs/default_text.json
        ;;
    sentence)
        text=assets/models/sentence-encoder recipe=sentence ccdit_config=sentence_ccdit.json
        [ -f "$text/model.safetensors" ] || python3 tools/text/fetch_sentence_encoder.py "$text"
        ;;
    hybrid)
        # The word encoder trained here beside the sentence encoder (text/hybrid_text_encoder).
        # From scratch (hybrid_ccdit.json is the fine-tune of tools/train_open_vocabulary.sh).
        sentence=assets/models/sentence-encoder recipe=hybrid ccdit_config=hybrid_scratch_ccdit.json
        [ -f "$sentence/model.safetensors" ] ||
            python3 tools/text/fetch_sentence_encoder.py "$sentence"
        stage text "$work/text" --mocmae "$work/mocmae" --config $configs/default_text.json
        text="$work/text-hybrid.json"
        printf '{"format": "come-hybrid-text", "version": 1, "words": "%s", "sentence": "%s"}\n' \
            "$(realpath "$work/text")" "$(realpath "$sentence")" > "$text"
        ;;
    *) echo "train-default: TEXT_ENCODER must be word, sentence or hybrid" >&2; exit 2 ;;
esac
stage ccdit "$work/ccdit" --mocmae "$work/mocmae" --text "$text" \
    --config $configs/$ccdit_config
# The stages without the ControlNet, stored as shipped (float16): Tables 1, 2 and 7 use it.
[ -f "$work/model-noctl/model.json" ] ||
    "$come" package --mocmae "$work/mocmae" --text "$text" --ccdit "$work/ccdit" \
        --data "$data" --out "$work/model-noctl" --half
# The MoCMAE decoder fine-tuned with its encoder frozen: the latent space the ccDIT learned
# stays, the reconstruction improves.
# Two runs, the second a warm restart of the learning rate (as the shipped model was trained).
stage decoder "$work/decoder" --model "$work/model-noctl" --config $configs/default_decoder.json
stage decoder "$work/decoder2" --model "$work/decoder/model" \
    --config $configs/default_decoder_2.json
stage controlnet "$work/controlnet" --model "$work/decoder2/model" \
    --config $configs/${recipe}_controlnet.json
# The evaluator judges the generator: its own networks, trained on the training split only.
if [ ! -f "$work/evaluator/evaluator.json" ]; then
    "$come" train evaluator --data "$data" --out "$work/evaluator" --run "$work/evaluator.run" \
        --steps "${EVALUATOR_STEPS:-1500}" --threads "$threads" --resume
fi
[ -f "$work/teacher/model.json" ] ||
    "$come" package --base-model "$work/decoder2/model" --controlnet "$work/controlnet" \
        --example-prompts $configs/example_prompts.json --out "$work/teacher" --int8-controlnet
# The consistency-distilled student beside the ccDIT: RUN/model is the shipped model.
stage lcm "$work/lcm" --model "$work/teacher" --config $configs/default_lcm.json
rm -rf "$work/model" && cp -r "$work/lcm/model" "$work/model"
echo "train-default: model directory $work/model"

# The tables of the model card, on the test split.
reports="$work/reports"
mkdir -p "$reports"
"$come" eval --model "$work/model" --data "$data" --evaluator "$work/evaluator" \
    --repeats "$EVAL_REPEATS" --mm-captions 30 --threads "$threads" \
    --out "$reports/t2m.md" --json "$reports/t2m.json"
for steps in 1 2 4; do  # the distilled student
    "$come" eval --model "$work/model" --data "$data" --evaluator "$work/evaluator" \
        --sampler lcm --steps "$steps" --repeats "$EVAL_REPEATS" --mm-captions 30 \
        --threads "$threads" --out "$reports/t2m_lcm$steps.md" --json "$reports/t2m_lcm$steps.json"
done
"$come" eval-mocmae --model "$work/model" --data "$data" --evaluator "$work/evaluator" \
    --out "$reports/mocmae.md" --png "$reports/mocmae_latents.png"
for mode in dense sparse end; do
    "$come" eval --model "$work/model" --data "$data" --evaluator "$work/evaluator" \
        --control "$mode" --threads "$threads" --out "$reports/control_$mode.md" \
        --json "$reports/control_$mode.json"
done
"$come" retrieval --model "$work/model" --data "$data" --out "$reports/retrieval.md"
echo "train-default: reports in $reports"

# INSTALL=1: ship the result (the model card is written by hand from the reports).
if [ "${INSTALL:-0}" = 1 ]; then
    card=$(mktemp)
    [ -f assets/models/default/MODEL_CARD.md ] && cp assets/models/default/MODEL_CARD.md "$card"
    rm -rf assets/models/default.new && cp -r "$work/model" assets/models/default.new
    [ -s "$card" ] && cp "$card" assets/models/default.new/MODEL_CARD.md
    rm -rf assets/models/default && mv assets/models/default.new assets/models/default
    rm -rf assets/evaluator && mkdir -p assets/evaluator
    cp "$work"/evaluator/{evaluator.json,evaluator.safetensors,vocabulary.json,Mean.npy,Std.npy} \
        assets/evaluator/
    rm -f "$card"
    echo "train-default: installed assets/models/default and assets/evaluator"
fi
