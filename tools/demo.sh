#!/usr/bin/env bash
# The main job on a fresh Debian 12 machine: install and build, import the Bandai Namco motion
# capture into a HumanML3D-format dataset, export one of its clips (a walk) as BVH and as GLB on the
# default mannequin, render a contact sheet, and open the viewer when a display is present.
# Safe to re-run (the import is skipped once done). Outputs go to ${COME_OUT_DIR:-out}/.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh

shared=${COME_SHARED_DIR:-../shared}
out=${COME_OUT_DIR:-out}
come=build/bin/come
mkdir -p "$out/demo"

if [ ! -f "$out/dataset/test.txt" ]; then
    archives=("$shared"/data/bandai-namco/bandai-namco-motion-dataset-*.tar.xz)
    [ -f "${archives[0]}" ] || { echo "demo: no Bandai Namco archives under $shared/data/bandai-namco (set COME_SHARED_DIR)" >&2; exit 1; }
    if [ ! -f "$out/bandai-namco/.extracted" ]; then
        echo "demo: extracting ${#archives[@]} archives into $out/bandai-namco"
        mkdir -p "$out/bandai-namco"
        for a in "${archives[@]}"; do tar -xJf "$a" -C "$out/bandai-namco"; done
        touch "$out/bandai-namco/.extracted"
    fi
    "$come" import-bvh --input "$out/bandai-namco" --rig assets/rigs/bandai.json \
        --captions assets/captions/bandai.json --out "$out/dataset" --overwrite
fi

# A test-split walk in the normal style (labels.tsv: id dataset content style take split file frames).
id=$(awk -F'\t' '$3 == "walk" && $4 == "normal" && $6 == "test" { print $1; exit }' "$out/dataset/labels.tsv")
[ -n "$id" ] || id=$(head -n 1 "$out/dataset/test.txt")
clip="$out/dataset/new_joint_vecs/$id.npy"
caption=$(head -n 1 "$out/dataset/texts/$id.txt" | cut -d'#' -f1)
echo "demo: clip $id: \"$caption\""

"$come" export --in "$clip" --out "$out/demo/$id.bvh" --fps 30
"$come" export --in "$clip" --out "$out/demo/$id.glb"
"$come" render --clip "$clip" --out "$out/demo/$id.png" --title "$caption"
echo "demo: wrote $out/demo/$id.bvh, $out/demo/$id.glb and $out/demo/$id.png"

if [ -n "${DISPLAY:-}" ] && [ -x build/bin/come-viewer ]; then
    exec build/bin/come-viewer --clip "$clip" --data "$out/dataset"
else
    echo "demo: no display (or no viewer build): open the files above in Blender or any glTF viewer"
fi
