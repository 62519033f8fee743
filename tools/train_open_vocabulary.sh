#!/usr/bin/env bash
# Retrains the text-conditioned stages of a packaged model on an open-vocabulary text encoder,
# every stage resumable: the model's MoCMAE is kept (latent space and decoder unchanged), a new
# ccDIT is trained (captions balanced by content), packaged as shipped (float16), a new
# ControlNet is trained against it, and the result is packaged (ControlNet int8) with the
# example prompts of tools/train/configs, evaluated with the shipped evaluator and the prompt
# suite, and (STUDENT=1, the default) given its distilled student (`come train lcm`).
# ENCODER picks the text encoder:
#   hybrid    (default) the base model's word-vocabulary encoder beside the pretrained sentence
#             encoder all-MiniLM-L6-v2 (fetched by tools/setup.sh): the base model's ccDIT
#             fine-tuned (`--init`) with the training captions augmented by
#             tools/train/configs/caption_synonyms.json and caption_phrases.json
#             (hybrid_*.json);
#   sentence  the sentence encoder alone (sentence_*.json).
# Here (2 cores): the hybrid ccDIT 23 min (the sentence one from scratch 44), the ControlNet
# 10 to 20 min and the student 45 min; the
# model card's open-vocabulary sections have what it measured. INSTALL=1 installs the result
# into assets/models/default.
# Environment: ENCODER, BASE_MODEL (default assets/models/default), STUDENT, INSTALL, and those
# of tools/train/pipeline.sh.
set -euo pipefail
cd "$(dirname "$0")/.."

source tools/train/pipeline.sh  # the dataset import and stage()
base=${BASE_MODEL:-assets/models/default}
kind=${ENCODER:-hybrid}
encoder=assets/models/sentence-encoder
[ -f "$encoder/model.safetensors" ] || python3 tools/text/fetch_sentence_encoder.py "$encoder"
init=()
case "$kind" in
    sentence) text="$encoder" ;;
    hybrid)
        # A fine-tune of the base model's ccDIT (its weights; the new inputs' start at zero).
        init=(--init "$base")
        # The base model's word encoder, kept as it is, beside the sentence encoder.
        text="$work/text-hybrid.json"
        printf '{"format": "come-hybrid-text", "version": 1, "words": "%s", "sentence": "%s"}\n' \
            "$(realpath "$base")" "$(realpath "$encoder")" > "$text"
        ;;
    *) echo "ENCODER must be hybrid or sentence, not '$kind'" >&2; exit 2 ;;
esac

stage ccdit "$work/ccdit-$kind" --mocmae "$base" --text "$text" "${init[@]}" \
    --config $configs/${kind}_ccdit.json
[ -f "$work/model-$kind-noctl/model.json" ] ||
    "$come" package --mocmae "$base" --text "$text" --ccdit "$work/ccdit-$kind" \
        --data "$data" --out "$work/model-$kind-noctl" --half
stage controlnet "$work/controlnet-$kind" --model "$work/model-$kind-noctl" \
    --config $configs/${kind}_controlnet.json
model="$work/model-$kind"
[ -f "$model/model.json" ] ||
    "$come" package --base-model "$work/model-$kind-noctl" --controlnet "$work/controlnet-$kind" \
        --example-prompts $configs/example_prompts.json --out "$model" --int8-controlnet
if [ "${STUDENT:-1}" = 1 ]; then
    stage lcm "$work/lcm-$kind" --model "$model" --config $configs/default_lcm.json
    model="$work/lcm-$kind/model"
fi

reports="$work/reports-$kind"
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
echo "train-open-vocabulary: reports in $reports"

if [ "${INSTALL:-0}" = 1 ]; then
    rm -rf assets/models/default.new && cp -r "$model" assets/models/default.new
    cp assets/models/default/MODEL_CARD.md assets/models/default.new/MODEL_CARD.md
    rm -rf assets/models/default && mv assets/models/default.new assets/models/default
    echo "train-open-vocabulary: installed assets/models/default (its sentence_encoder/ is git-ignored;"
    echo "  tools/setup.sh fetches it on other machines)"
fi
