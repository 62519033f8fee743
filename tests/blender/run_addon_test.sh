#!/usr/bin/env bash
# The Blender add-on test (addon_test.py) in a throw-away Blender user folder, so the user's own
# add-ons and preferences are neither used nor touched. Exit 77 (skipped) without Blender, except
# under CI=true, where that fails.
# Usage: run_addon_test.sh ADDON.zip MODEL_DIR MANNEQUIN.glb OUT_DIR
set -euo pipefail
if ! command -v blender >/dev/null; then
    echo "blender add-on: blender not on PATH (tools/setup.sh --with-test-tools installs it)"
    case "${CI:-}" in true | 1) exit 1 ;; *) exit 77 ;; esac
fi
out=$4
rm -rf "$out" && mkdir -p "$out/user"
# The add-on must find the libcome inside its zip, not one from the environment.
env -u COME_LIBRARY -u COME_MODEL BLENDER_USER_CONFIG="$out/user/config" \
    BLENDER_USER_SCRIPTS="$out/user/scripts" \
    blender -b --factory-startup --python-exit-code 1 \
    --python "$(dirname "$0")/addon_test.py" -- "$1" "$2" "$3" "$out" 2>&1 |
    grep -v "^$" | tail -n 60
exit "${PIPESTATUS[0]}"
