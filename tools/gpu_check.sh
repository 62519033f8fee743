#!/usr/bin/env bash
# The GPU check: builds COME against the machine's own PyTorch (its LibTorch with CUDA), runs the
# suite with a CUDA device present (the CUDA tests then run instead of skipping), the latency
# benchmark (shipped model and the paper's 10 x 512 configuration; float32, bfloat16, float16;
# batch 1 and 32) and a short training-throughput run on the GPU, and writes one report.
#
#   tools/gpu_check.sh --prepare   here, with Debian's packages: downloads the -dev packages the
#                                  build needs into .gpu/debs (git-ignored) for a machine that
#                                  has no package registry
#   tools/gpu_check.sh [OUT_DIR]   on the GPU machine (carry .gpu): unpacks them, builds in
#                                  build-gpu/, writes OUT_DIR/gpu_report.md (default out/gpu)
set -euo pipefail
cd "$(dirname "$0")/.."

dev_packages=(nlohmann-json3-dev libglm-dev libtinygltf-dev libassimp-dev libassimp5 libgtest-dev
    libstb-dev libstb0 libdraco-dev libdraco4 libminizip1 libpugixml1v5 libzzip-0-13)

if [ "${1:-}" = "--prepare" ]; then
    mkdir -p .gpu/debs
    grep -qs '^/.gpu/' .git/info/exclude || echo /.gpu/ >>.git/info/exclude
    (cd .gpu/debs && apt-get download "${dev_packages[@]}")
    echo "gpu_check: $(ls .gpu/debs | wc -l) packages in .gpu/debs; carry .gpu to the GPU machine"
    exit 0
fi

out=${1:-out/gpu}
mkdir -p "$out"
report="$out/gpu_report.md"
log="$out/gpu_check.log"
exec > >(tee "$log") 2>&1

# The build's packages, unpacked into a private root where the machine lacks them.
root=$PWD/.gpu/root
if [ -d .gpu/debs ] && ! [ -f /usr/include/nlohmann/json.hpp ]; then
    mkdir -p "$root"
    for deb in .gpu/debs/*.deb; do dpkg -x "$deb" "$root"; done
    export CMAKE_PREFIX_PATH="$root/usr:${CMAKE_PREFIX_PATH:-}"
    export CPATH="$root/usr/include:${CPATH:-}"
    export LIBRARY_PATH="$root/usr/lib/x86_64-linux-gnu:${LIBRARY_PATH:-}"
    export LD_LIBRARY_PATH="$root/usr/lib/x86_64-linux-gnu:${LD_LIBRARY_PATH:-}"
fi

torch_cmake=$(python3 -c "import torch; print(torch.utils.cmake_prefix_path)")
torch_version=$(python3 -c "import torch; print(torch.__version__, 'CUDA', torch.version.cuda)")
gpu=$(nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader | head -1)
jobs=$(nproc)
echo "gpu_check: $gpu; PyTorch $torch_version; $jobs cores"

start=$(date +%s)
cmake -S . -B build-gpu -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$torch_cmake" \
    -DCOME_BUILD_VIEWER=OFF -DCOME_SHARED_DIR="${COME_SHARED_DIR:-$PWD/../shared}" >/dev/null
cmake --build build-gpu -j"$jobs"
built=$(($(date +%s) - start))

# The suite with the GPU visible; what needs ../shared skips where it did not travel.
set +e
ctest --test-dir build-gpu -j"$jobs" --output-on-failure >"$out/ctest.log" 2>&1
ctest_status=$?
set -e
cuda_tests=$(build-gpu/tests/runtime/test_compute_device --gtest_filter='*Cuda*' 2>&1 | tail -3)

latency=$(build-gpu/bin/bench_latency --device cuda:0 --precision float32,bfloat16,float16 \
    --batch 1,32 --threads "$jobs" --runs 20 --samplers dpmpp-ode:10,ddim:3,ddim:1)
latency_cpu=$(build-gpu/bin/bench_latency --device cpu --batch 1 --threads "$jobs" --runs 5)
training=$(build-gpu/bin/bench_training_throughput --device cuda:0 --threads "$jobs" --runs 10)

{
    echo "# GPU check"
    echo
    echo "- GPU: $gpu"
    echo "- PyTorch (LibTorch): $torch_version; $jobs CPU cores"
    echo "- build: ${built} s; ctest: $(tail -3 "$out/ctest.log" | grep -m1 'tests passed' || echo "exit $ctest_status")"
    echo "- CUDA tests (test_compute_device, *Cuda*): $(echo "$cuda_tests" | tr '\n' ' ')"
    echo
    echo "## Generation latency, 196-frame clips (bench_latency): 10 DPM-Solver++ steps, 3 and 1 DDIM"
    echo
    echo "$latency"
    echo
    echo "The same binary on this machine's CPU:"
    echo
    echo "$latency_cpu"
    echo
    echo "## Training throughput (bench_training_throughput)"
    echo
    echo "$training"
} >"$report"
echo "gpu_check: wrote $report"
exit "$ctest_status"
