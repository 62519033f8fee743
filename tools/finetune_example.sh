#!/usr/bin/env bash
# The README's own-motion-capture recipe, end to end and measured: takes in a plain folder on
# rigs that are not Bandai's layout, a captions CSV, `come import`, `come train finetune` of the
# shipped model, and the per-content checks of the fine-tuned model.
#
# The takes are Bandai Namco captures written by `come export` onto three other rigs (SMPL
# names as 30 fps BVH, the mannequin as GLB, the Bandai skeleton in centimetres as 60 fps BVH),
# of the contents the shipped model does not yet know (bow, guide, walk back / left / right,
# call, punch, kick, slash, dance) plus a rehearsal share of every other content (4 training
# takes each) so the fine-tune does not forget them. The Bandai test takes of every content are
# pinned to the test split with the CSV's split column: the held-out report measures takes that
# neither the shipped model nor the fine-tune trained on.
# Environment: COME_SHARED_DIR (default ../shared), WORK (default out/train-default: the Bandai
# import is shared with tools/train_default.sh), OUT (default out/finetune-example), THREADS,
# STEPS (fine-tune steps, default 600), SEEDS (per-content checks, default 8), CONTENTS (the
# contents taken whole, space-separated; default the not-yet-known ones above), REPEATS (of the
# held-out T2M report, default 5), CONFIG (the fine-tune's stage settings, default
# tools/train/configs/finetune_example.json: contents balanced).
set -euo pipefail
cd "$(dirname "$0")/.."

source tools/train/pipeline.sh  # $come, $data (the Bandai import), $work, $threads
out=${OUT:-out/finetune-example}
takes="$out/takes"
mkdir -p "$takes"
start=$(date +%s)

# 1. The takes onto other rigs, and the captions CSV (file, caption, content, style, split).
if [ ! -f "$takes/captions.csv" ]; then
    python3 - "$data" "$work/bandai-namco" "$takes" "${CONTENTS:-}" > "$takes/plan.tsv" <<'EOF'
import csv, os, sys
data, raw, takes, contents = sys.argv[1:5]
whole = set(contents.split()) or {"bow", "guide", "walk-back", "walk-left", "walk-right",
        "call", "punch", "kick", "slash", "dance-short", "dance-long", "respond"}
rigs = [("bvh", "builtin:smpl", "30"), ("glb", "assets/characters/mannequin.glb", "30"),
        ("bvh", "builtin:bandai", "60")]
takes_of = {}  # source -> (content, style, split, captions)
with open(os.path.join(data, "labels.tsv")) as f:
    for row in csv.DictReader(f, delimiter="\t"):
        if row["id"].startswith("M") or row["source"] in takes_of:
            continue
        lines = open(os.path.join(data, "texts", row["id"] + ".txt")).read().splitlines()
        captions = [l.split("#")[0] for l in lines if l.strip()]
        takes_of[row["source"]] = (row["dataset"], row["content"], row["style"], row["split"],
                                   captions)
chosen, train_count = [], {}
for source in sorted(takes_of):
    dataset, content, style, split, captions = takes_of[source]
    if split == "val":
        continue
    if split == "train" and content not in whole:
        train_count[content] = train_count.get(content, 0) + 1
        if train_count[content] > 4:
            continue
    if split == "test" and content not in whole:
        if sum(1 for s in chosen if s[2] == content and s[4] == "test") >= 2:
            continue
    chosen.append((source, dataset, content, style, split, captions))
with open(os.path.join(takes, "captions.csv"), "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["file", "caption", "content", "style", "split"])
    for i, (source, dataset, content, style, split, captions) in enumerate(chosen):
        ext, character, fps = rigs[i % len(rigs)]
        name = f"{content}/{os.path.splitext(source)[0]}.{ext}"
        folder = "Bandai-Namco-Research-Motiondataset-" + dataset.split("-")[1]
        print("\t".join([os.path.join(raw, "dataset", folder, "data", source),
                         os.path.join(takes, name), character, fps]))
        for c in captions:
            w.writerow([name, c, content, style, "test" if split == "test" else ""])
EOF
fi
# Every take of the plan exported (an interrupted run exports the rest).
n=$(wc -l < "$takes/plan.tsv")
i=0
while IFS=$'\t' read -r src dst character fps; do
    i=$((i + 1))
    mkdir -p "$(dirname "$dst")"
    [ -f "$dst" ] || "$come" export --in "$src" --character "$character" --fps "$fps" \
        --out "$dst" > /dev/null
    if [ $((i % 20)) -eq 0 ] || [ "$i" -eq "$n" ]; then
        echo "finetune-example: exported $i/$n takes" >&2
    fi
done < "$takes/plan.tsv"

# 2. Import: each rig mapped by its names or shape, units and up axis from the skeleton.
dataset="$out/dataset"
[ -f "$dataset/train.txt" ] ||
    "$come" import --takes "$takes" --captions "$takes/captions.csv" --out "$dataset" \
        --lexicon assets/captions/bandai.json --val 0.05 --test 0 --overwrite
imported=$(date +%s)

# 3. Fine-tune the shipped model (resumable: re-run the script after an interruption).
[ -n "${IMPORT_ONLY:-}" ] && exit 0
[ -f "$out/run/model/model.json" ] ||
    "$come" train finetune --data "$dataset" --out "$out/run" --steps "${STEPS:-600}" \
        --config "${CONFIG:-tools/train/configs/finetune_example.json}" --threads "$threads" --resume \
        --repeats "${REPEATS:-5}"
tuned=$(date +%s)

# 4. What each content's clips show now (the card's per-content checks; the shipped model's
# rates are in its card).
"$come" eval-prompts --suite assets/eval/prompt_suite.json --model "$out/run/model" \
    --data "$data" --seeds "${SEEDS:-8}" --threads "$threads" --out "$out/eval_prompts.md" \
    --json "$out/eval_prompts.json"
end=$(date +%s)
echo "finetune-example: export + import $(( (imported - start) / 60 )) min, fine-tune + report" \
    "$(( (tuned - imported) / 60 )) min, per-content checks $(( (end - tuned) / 60 )) min"
echo "finetune-example: report $out/run/report.md, model $out/run/model" \
    "(build/bin/come-viewer --model $out/run/model)"
