#!/usr/bin/env bash
# Renders assets/screenshots/blender_addon.png: Blender under Xvfb with the add-on's panel, after
# generating onto the default mannequin (needs a build with come_motion.zip, blender, xvfb-run).
# Usage: tools/blender/addon_screenshot.sh [BUILD_DIR] [OUT.png]
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build}
out=${2:-assets/screenshots/blender_addon.png}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# Opening a .blend file keeps Blender's splash screen closed.
blender -b --factory-startup --python-expr \
    "import bpy; bpy.ops.wm.save_as_mainfile(filepath='$work/empty.blend')" >/dev/null
env -u COME_LIBRARY BLENDER_USER_SCRIPTS="$work/scripts" BLENDER_USER_CONFIG="$work/config" \
    xvfb-run -a -s "-screen 0 1600x900x24" blender --factory-startup "$work/empty.blend" \
    --python tools/blender/addon_screenshot.py -- "$build/come_motion.zip" \
    "$PWD/assets/models/default" "$PWD/assets/characters/mannequin.glb" "$work/shot.png" \
    >"$work/blender.log" 2>&1 || { tail -n 40 "$work/blender.log"; exit 1; }
mv "$work/shot.png" "$out"
echo "addon_screenshot: wrote $out"
