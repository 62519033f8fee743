#!/usr/bin/env bash
# The full test suite on a fresh Debian 12 machine: install, build, run every test.
# Safe to re-run. Environment: BUILD_DIR (default build), FUZZ_SECONDS (per fuzz target after the
# tests, default 60; 0 skips fuzzing), FUZZ_SEED (default 1, so a run repeats the last one's
# search; set it empty for a fresh one), CI (true: a test whose independent checker, such as the
# glTF validator, Blender or Xvfb, is missing fails instead of skipping).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh --with-test-tools
ctest --test-dir "${BUILD_DIR:-build}" --output-on-failure -j"$(nproc)"
# Short fuzzing runs (separate clang build in build-fuzz/); a finding fails the suite and lands in
# fuzz/regressions/, which the ctest run above replays from then on.
if [ "${FUZZ_SECONDS:-60}" != 0 ]; then
    FUZZ_SEED=${FUZZ_SEED-1} tools/fuzz.sh "${FUZZ_SECONDS:-60}"
fi
