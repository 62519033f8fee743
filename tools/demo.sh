#!/usr/bin/env bash
# The main job on a fresh Debian 12 machine: install and build, generate a clip from a prompt with
# the embedded default model (assets/models/default), export it as BVH and as GLB on the default
# mannequin, render a contact sheet, and open the viewer (with the model loaded) when a display
# is present. Safe to re-run. Outputs go to ${COME_OUT_DIR:-out}/demo/.
# Usage: tools/demo.sh ["PROMPT"] (default: the model's first example prompt).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh --target come_apps # libcome, `come`, the viewer (tools/test.sh builds the rest)

out=${COME_OUT_DIR:-out}/demo
bin=${BUILD_DIR:-build}/bin
come=$bin/come
model=${COME_MODEL_DIR:-assets/models/default}
mkdir -p "$out"
[ -f "$model/model.json" ] || { echo "demo: no model at $model" >&2; exit 1; }

# model.json is written with one array element per line: take the first example prompt.
first_example=$(sed -n '/"example_prompts"/,/]/p' "$model/model.json" | sed -n '2s/^ *"\(.*\)",\{0,1\}$/\1/p')
prompt=${1:-${first_example:-a person walks forward}}
echo "demo: \"$prompt\""
"$come" generate --model "$model" --prompt "$prompt" --seconds 6 --cfg 2.5 --steps 10 \
    --seed 1 --out "$out/generated.npy"
"$come" export --in "$out/generated.npy" --out "$out/generated.bvh" --fps 30
"$come" export --in "$out/generated.npy" --out "$out/generated.glb" --foot-lock
"$come" render --clip "$out/generated.npy" --out "$out/generated.png" --title "$prompt"
echo "demo: wrote $out/generated.bvh, $out/generated.glb and $out/generated.png"

if [ -n "${DISPLAY:-}" ] && [ -x "$bin/come-viewer" ]; then
    exec "$bin/come-viewer" --model "$model" --clip "$out/generated.npy"
else
    echo "demo: no display (or no viewer build): open the files above in Blender or any glTF viewer"
fi
