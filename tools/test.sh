#!/usr/bin/env bash
# The full test suite on a fresh Debian 12 machine: install, build, run every test.
# Safe to re-run. Environment: BUILD_DIR (default build).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh --with-test-tools
ctest --test-dir "${BUILD_DIR:-build}" --output-on-failure -j"$(nproc)"
