# Shared by the training scripts (sourced from the repository root): settings, the Bandai Namco
# import into $data, and stage() that runs `come train STAGE` unless its run has finished.
# Environment: COME_SHARED_DIR (default ../shared), WORK (default out/train-default), THREADS
# (default: all cores), EVAL_REPEATS (default 5).
shared=${COME_SHARED_DIR:-../shared}
work=${WORK:-out/train-default}
threads=${THREADS:-$(nproc)}
come=build/bin/come
configs=tools/train/configs  # sizes and step counts of the shipped model, one file per stage
EVAL_REPEATS=${EVAL_REPEATS:-5}
[ -x "$come" ] || tools/setup.sh
mkdir -p "$work"

data="$work/bandai-namco-motion"  # its name is what shipped files record
if [ ! -f "$data/test.txt" ]; then
    raw="$work/bandai-namco"
    if [ ! -f "$raw/.extracted" ]; then
        mkdir -p "$raw"
        for a in "$shared"/data/bandai-namco/bandai-namco-motion-dataset-*.tar.xz; do
            tar -xJf "$a" -C "$raw"
        done
        touch "$raw/.extracted"
    fi
    "$come" import-bvh --input "$raw" --rig assets/rigs/bandai.json \
        --captions assets/captions/bandai.json --out "$data" --overwrite
fi

# Runs `come train STAGE ...` unless the run already finished (weights written).
stage() {
    local name=$1 run=$2
    shift 2
    if [ -f "$run/weights.safetensors" ]; then
        echo "train: $name done ($run)"
        return
    fi
    echo "train: $name -> $run"
    "$come" train "$name" --data "$data" --out "$run" --threads "$threads" --resume "$@"
}

