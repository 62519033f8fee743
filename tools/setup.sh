#!/usr/bin/env bash
# Installs what is missing (Debian 12, apt-get), then configures and builds COME (Release).
# Safe to re-run. Usage: tools/setup.sh [--deps-only] [extra CMake arguments...]
# Environment: BUILD_DIR (default build), BUILD_TYPE (default Release), JOBS (default nproc).
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
    build-essential cmake pkg-config git xz-utils ca-certificates
    libtorch-dev libopenblas0-openmp   # LibTorch 1.13; OpenBLAS makes its matrix products ~25x faster
    libglfw3-dev libglm-dev libimgui-dev libtinygltf-dev libassimp-dev nlohmann-json3-dev libstb-dev
    libgtest-dev
    libgloo-dev                        # Gloo headers for LibTorch's c10d (distributed training)
    xvfb xauth libgl1-mesa-dri         # headless OpenGL for the viewer tests and screenshots
    assimp-utils                       # an independent reader the export tests check against
    clang libclang-rt-14-dev           # libFuzzer + ASan/UBSan runtimes for tools/fuzz.sh
)

deps_only=0
while [ $# -gt 0 ]; do
    case "$1" in
        --deps-only) deps_only=1; shift ;;
        --with-test-tools) packages+=(blender); shift ;;
        *) break ;;
    esac
done

# Node.js runs the Khronos glTF validator (npm package gltf-validator); machines here have it.
command -v npm >/dev/null || packages+=(nodejs npm)

missing=()
for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
    echo "setup: installing ${missing[*]}"
    sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    $sudo apt-get update -q
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# The glTF validator, installed once into tools/node_modules (npm registry).
if [ ! -f tools/node_modules/gltf-validator/package.json ] && command -v npm >/dev/null; then
    echo "setup: installing gltf-validator (npm)"
    (cd tools && npm install --no-audit --no-fund --silent gltf-validator@2.0.0-dev.3.10 >/dev/null) ||
        echo "setup: warning: npm could not install gltf-validator; its tests will skip"
fi

if ((deps_only)); then
    exit 0
fi

build_dir=${BUILD_DIR:-build}
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE="${BUILD_TYPE:-Release}" "$@"
cmake --build "$build_dir" -j"${JOBS:-$(nproc)}"
