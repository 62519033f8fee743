#!/usr/bin/env bash
# The full test suite on a fresh Debian 12 machine: install, build, run every test.
# Safe to re-run. Environment: BUILD_DIR (default build), LIBTORCH2 (0 skips the second build,
# against LibTorch 2.x with CUDA, in LIBTORCH2_BUILD_DIR, default build-libtorch2), FUZZ_SECONDS (per fuzz target after the
# tests, default 30; 0 skips fuzzing), FUZZ_SEED (default 1, so a run repeats the last one's
# search; set it empty for a fresh one), CI (true: a test whose independent checker, such as the
# glTF validator, Blender or Xvfb, is missing fails instead of skipping).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh --deps-only --with-test-tools
# The LibTorch 2.x wheels (about 2.5 GB) download while the first build compiles.
if [ "${LIBTORCH2:-1}" != 0 ]; then
    wheels_log=$(mktemp)
    tools/setup.sh --deps-only --libtorch-pip >"$wheels_log" 2>&1 &
    wheels=$!
fi
tools/setup.sh --with-test-tools
ctest --test-dir "${BUILD_DIR:-build}" --output-on-failure -j"$(nproc)"
# The same suite built against LibTorch 2.x with CUDA (the pinned PyPI wheel) in its own folder;
# its tests run on the CPU, and those that need a GPU skip saying so (tools/gpu_check.sh runs
# them on one).
if [ "${LIBTORCH2:-1}" != 0 ]; then
    wheels_ok=0
    wait "$wheels" && wheels_ok=1
    cat "$wheels_log"
    rm -f "$wheels_log"
    ((wheels_ok)) || { echo "test: installing the LibTorch 2.x wheels failed" >&2; exit 1; }
    BUILD_DIR=${LIBTORCH2_BUILD_DIR:-build-libtorch2} tools/setup.sh --libtorch-pip
    ctest --test-dir "${LIBTORCH2_BUILD_DIR:-build-libtorch2}" --output-on-failure -j"$(nproc)"
fi
# Short fuzzing runs (separate clang build in build-fuzz/); a finding fails the suite and lands in
# fuzz/regressions/, which the ctest run above replays from then on.
if [ "${FUZZ_SECONDS:-20}" != 0 ]; then
    FUZZ_SEED=${FUZZ_SEED-1} tools/fuzz.sh "${FUZZ_SECONDS:-20}"
fi
