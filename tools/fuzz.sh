#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan, no LibTorch) into build-fuzz/ and runs each
# for SECONDS (default 60), two at a time. A crash, leak, timeout or out-of-memory input is copied
# into fuzz/regressions/<target>/ (the normal test run replays that folder from then on) and the
# script fails.
# Usage: tools/fuzz.sh [seconds-per-target] [target...]
# Environment: BUILD_DIR (default build-fuzz), JOBS (parallel runs, default 2), BUILD_JOBS
# (default JOBS),
# COME_SHARED_DIR (default ../shared: real files cut into seeds, never committed), FUZZ_SEED
# (libFuzzer's -seed; unset draws a new one each run, tools/test.sh fixes it so CI repeats).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
build=${BUILD_DIR:-build-fuzz}
jobs=${JOBS:-2}
seed_flag=()
[ -n "${FUZZ_SEED:-}" ] && seed_flag=(-seed="$FUZZ_SEED")
shared=${COME_SHARED_DIR:-../shared}

cmake -S fuzz -B "$build" -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ >/dev/null
cmake --build "$build" -j"${BUILD_JOBS:-$jobs}"

targets=("$@")
if ((${#targets[@]} == 0)); then
    for f in fuzz/fuzz_*.cpp; do
        t=$(basename "$f" .cpp)
        targets+=("${t#fuzz_}")
    done
fi

# Seeds cut from ../shared into the build folder (the data's licence keeps it out of git).
seeds="$build/seeds"
if [ -d "$shared/data" ] && [ ! -f "$seeds/.shared-stamp" ]; then
    tmp=$(mktemp -d)
    archive="$shared/data/bandai-namco/bandai-namco-motion-dataset-1.tar.xz"
    if [ -f "$archive" ]; then
        tar -xJf "$archive" -C "$tmp" --wildcards '*/dataset-1_walk_normal_001.bvh' \
            '*/dataset-1_kick_normal_001.bvh' 2>/dev/null || true
        # The real hierarchy with its first 3 frames: small inputs mutate fast.
        find "$tmp" -name '*.bvh' | while read -r f; do
            awk 'BEGIN { n = -1 } /^Frames:/ { print "Frames: 3"; next }
                 /^Frame Time:/ { print; n = 0; next }
                 n < 0 { print; next } n < 3 { print; n++ }' "$f" | tr -d '\r' \
                >"$seeds/bvh/$(basename "$f")"
        done
    fi
    ref="$shared/data/humanml3d-reference"
    [ -f "$ref/Mean.npy" ] && cp "$ref/Mean.npy" "$ref/target_offsets.npy" "$seeds/npy/"
    vocab="$shared/data/clip/bpe_simple_vocab_16e6.txt.gz"
    if [ -f "$vocab" ]; then
        gzip -dc "$vocab" | head -n 200 >"$seeds/clip_tokenizer/merges_head.txt" || true
        gzip -c "$seeds/clip_tokenizer/merges_head.txt" >"$seeds/gzip/merges_head.txt.gz"
    fi
    rm -rf "$tmp"
    touch "$seeds/.shared-stamp"
fi

# One target: the first corpus folder is the build's own (libFuzzer adds what it finds there);
# the committed seeds, crash files and cut seeds follow.
run_one() {
    local t=$1
    local log="$build/logs/$t.log" artifacts="$build/artifacts/$t/"
    mkdir -p "$build/corpus/$t" "$artifacts" "$build/logs"
    if "$build/fuzz_$t" -max_total_time="$seconds" "${seed_flag[@]}" -timeout=30 -rss_limit_mb=2048 \
        -print_final_stats=1 -artifact_prefix="$artifacts" \
        "$build/corpus/$t" "fuzz/corpus/$t" "fuzz/regressions/$t" "$seeds/$t" >"$log" 2>&1; then
        local execs cov
        execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
        cov=$(grep -E '^#[0-9]+.*(DONE|pulse|NEW|REDUCE)' "$log" | tail -n 1 |
              sed -E 's/.*cov: ([0-9]+) ft: ([0-9]+) corp: ([0-9]+).*/cov \1, ft \2, corpus \3/')
        echo "fuzz: $t: ok, ${seconds} s, $execs runs, $cov"
    else
        mkdir -p "fuzz/regressions/$t"
        cp "$artifacts"* "fuzz/regressions/$t/" 2>/dev/null || true
        echo "fuzz: $t: FAILED (log $log; inputs copied to fuzz/regressions/$t/):"
        grep -E 'ERROR|SUMMARY|fuzz property|uncaught|terminate' "$log" | head -n 5
        return 1
    fi
}

failed=0
running=0
for t in "${targets[@]}"; do
    if [ ! -x "$build/fuzz_$t" ]; then
        echo "fuzz: no target $t"
        exit 2
    fi
    if ((running >= jobs)); then
        wait -n || failed=1
        running=$((running - 1))
    fi
    run_one "$t" &
    running=$((running + 1))
done
while ((running > 0)); do
    wait -n || failed=1
    running=$((running - 1))
done
if ((failed)); then
    echo "fuzz: FAILED (replay with: $build/fuzz_TARGET fuzz/regressions/TARGET/FILE)"
    exit 1
fi
echo "fuzz: all ${#targets[@]} targets ran ${seconds} s each without a finding"
