// Generation latency of one 196-frame clip (text encoding, 10 guided DPM-Solver++ steps, MoCMAE
// decoding), median over repeated runs after warm-up, at each thread count, for the paper-size
// configuration (random weights: speed does not depend on their values), the embedded
// configuration and the shipped default model; in the same run the machine's matrix-multiply
// rate and each model's analytic FLOPs per clip, so the report states the achieved fraction.
//   bench_latency [--runs 7] [--threads 1,2] [--model DIR]
#include <unistd.h>

#include <filesystem>

#include "bench_common.hpp"
#include "model/flops.hpp"
#include "runtime/latent_generation.hpp"
#include "runtime/model_directory.hpp"
#include "runtime/random_model.hpp"

namespace {

struct Subject {
    std::string name;
    std::filesystem::path dir;
};

// FLOPs of one clip: 10 steps x 2 (CFG) denoiser evaluations plus the decoder.
double clipFlops(const come::ModelManifest& m, int frames, int steps, int64_t words) {
    const int factor = 1 << m.config.mocmae.downsampleLayers;
    return 2.0 * steps * come::model::ccditFlops(m.config.ccdit, frames / factor, words) +
           come::model::mocmaeDecoderFlops(m.config.mocmae, frames);
}

}  // namespace

int main(int argc, char** argv) {
    const int runs = std::atoi(come::bench::option(argc, argv, "runs", "7").c_str());
    if (runs < 1 || runs > 1000) return std::fprintf(stderr, "--runs must be in 1..1000\n"), 2;
    const auto threads = come::bench::threadCounts(argc, argv);
    const std::filesystem::path scratch =
        std::filesystem::temp_directory_path() / ("come-bench-" + std::to_string(getpid()));
    std::vector<Subject> subjects;
    for (const char* config : {"paper", "embedded"}) {
        come::RandomModelOptions o;
        o.config = config;
        o.withControlNet = false;
        subjects.push_back({std::string(config) + " config (random weights)", scratch / config});
        come::writeModelDirectory(subjects.back().dir, come::makeRandomModel(o));
    }
    const std::string shipped = come::bench::option(argc, argv, "model", COME_DEFAULT_MODEL_DIR);
    if (std::filesystem::exists(std::filesystem::path(shipped) / "model.json"))
        subjects.push_back({"shipped default model", shipped});

    const std::string prompt = "a person walks forward and waves the right hand";
    const int frames = 196, steps = 10;
    std::printf(
        "| model | ccDIT | threads | latency (s) | GFLOP / clip | achieved GFLOP/s | "
        "matmul GFLOP/s | fraction |\n| --- | --- | --- | --- | --- | --- | --- | --- |\n");
    for (int t : threads) {
        at::set_num_threads(t);
        const double peak = come::bench::matmulGflops();
        for (const auto& s : subjects) {
            const come::LoadedModel m = come::loadModelDirectory(s.dir);
            come::LatentBatchRequest request;  // exactly come::Generator's pipeline
            request.prompts = {prompt};
            request.frames = {frames};
            request.steps = steps;
            torch::NoGradGuard noGrad;
            const double latency =
                come::bench::medianSeconds([&] { come::generateBatch(m, request); }, runs);
            const auto words = static_cast<int64_t>(
                m.textEncoder->encode({prompt}).wordMask.sum().item<int64_t>());
            const double gflop = clipFlops(m.manifest, frames, steps, words) / 1e9;
            const auto& c = m.manifest.config.ccdit;
            std::printf("| %s | %lld x %lld | %d | %.3f | %.2f | %.1f | %.1f | %.1f%% |\n",
                        s.name.c_str(), static_cast<long long>(c.depth),
                        static_cast<long long>(c.width), t, latency, gflop, gflop / latency, peak,
                        100.0 * gflop / latency / peak);
            std::fflush(stdout);
        }
    }
    std::filesystem::remove_all(scratch);
    return 0;
}
