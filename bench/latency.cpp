// Generation latency of 196-frame clips (text encoding, the guided sampler's steps, MoCMAE
// decoding), median over repeated runs after warm-up, at each thread count, device precision,
// batch size and sampler (default the 10-step DPM-Solver++ ODE; --samplers ddim:3,ddim:1 side by
// side), for the paper-size configuration (random weights: speed does not depend on their
// values), the embedded configuration and the shipped default model; in the same run the
// device's matrix-multiply rate and each model's analytic FLOPs per clip, so the report states
// the achieved fraction.
//   bench_latency [--runs 7] [--threads 1,2] [--model DIR] [--device cpu|cuda:N]
//                 [--precision float32,bfloat16,float16] [--batch 1,32] [--profile trace.json]
//                 [--samplers dpmpp-ode:10,ddim:3]
// --profile also records one more generation of the last model (first thread count, precision,
// batch and sampler) as a Chrome trace of every operator (open it in Perfetto or chrome://tracing).
#include <unistd.h>

#include <filesystem>

#include <torch/csrc/autograd/profiler_legacy.h>

#include "bench_common.hpp"
#include "model/flops.hpp"
#include "runtime/compute_device.hpp"
#include "runtime/generator.hpp"
#include "runtime/latent_generation.hpp"
#include "runtime/model_directory.hpp"
#include "runtime/random_model.hpp"

namespace {

struct Subject {
    std::string name;
    std::filesystem::path dir;
};

struct SamplerSteps {
    come::SamplerChoice sampler;
    int steps;
};

// "name:steps,name:steps" (exits with a message when malformed).
std::vector<SamplerSteps> samplerList(int argc, char** argv) {
    std::vector<SamplerSteps> out;
    for (const std::string& item :
         come::bench::listOption(argc, argv, "samplers", "dpmpp-ode:10")) {
        const size_t colon = item.find(':');
        try {
            const int steps = colon == std::string::npos ? 0 : std::stoi(item.substr(colon + 1));
            if (steps < 1 || steps > 1000) throw std::invalid_argument("steps");
            out.push_back({come::parseSamplerChoice(item.substr(0, colon)), steps});
        } catch (const std::exception& e) {
            std::fprintf(stderr, "--samplers: '%s' is not NAME:STEPS (1..1000): %s\n", item.c_str(),
                         e.what());
            std::exit(2);
        }
    }
    return out;
}

// `batch` clips of one prompt: exactly come::Generator's pipeline.
come::LatentBatchRequest clipRequest(const std::string& prompt, int frames, int batch,
                                     const SamplerSteps& sampler) {
    come::LatentBatchRequest request;
    request.prompts.assign(static_cast<size_t>(batch), prompt);
    request.frames.assign(static_cast<size_t>(batch), frames);
    request.sampler = sampler.sampler;
    request.steps = sampler.steps;
    return request;
}

// FLOPs of one clip: steps x 2 (CFG) denoiser evaluations, 1 for the distilled student (its
// guidance is an input), plus the decoder.
double clipFlops(const come::ModelManifest& m, int frames, const SamplerSteps& sampler,
                 int64_t words) {
    const int factor = 1 << m.config.mocmae.downsampleLayers;
    const double branches = sampler.sampler == come::SamplerChoice::kLcm ? 1.0 : 2.0;
    return branches * sampler.steps *
               come::model::ccditFlops(m.config.ccdit, frames / factor, words) +
           come::model::mocmaeDecoderFlops(m.config.mocmae, frames);
}

}  // namespace

int main(int argc, char** argv) {
    const int runs = std::atoi(come::bench::option(argc, argv, "runs", "7").c_str());
    if (runs < 1 || runs > 1000) return std::fprintf(stderr, "--runs must be in 1..1000\n"), 2;
    const auto threads = come::bench::threadCounts(argc, argv);
    const std::vector<SamplerSteps> samplers = samplerList(argc, argv);  // before any file is made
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
    const int frames = 196;
    const std::string deviceOption = come::bench::option(argc, argv, "device", "cpu");
    std::vector<come::ComputePlacement> placements;
    for (const std::string& precision :
         come::bench::listOption(argc, argv, "precision", "float32")) {
        try {
            placements.push_back(come::resolveCompute({deviceOption, precision}));
        } catch (const std::exception& e) {
            return std::fprintf(stderr, "%s\n", e.what()), 2;
        }
    }
    const auto batches = come::bench::intListOption(argc, argv, "batch", "1", 1, 64);
    std::printf(
        "| model | ccDIT | device | precision | threads | batch | sampler | latency (s) | "
        "per clip (ms) | GFLOP / clip | achieved GFLOP/s | matmul GFLOP/s | fraction |\n"
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
    for (int t : threads) {
        at::set_num_threads(t);
        for (const auto& placement : placements) {
            const double peak = come::bench::matmulGflops(placement.device, placement.dtype);
            for (const auto& s : subjects) {
                const come::LoadedModel m = come::loadModelDirectory(s.dir, {}, placement);
                for (int batch : batches)
                    for (const SamplerSteps& sampler : samplers) {
                        const come::LatentBatchRequest request =
                            clipRequest(prompt, frames, batch, sampler);
                        c10::InferenceMode inference;
                        // generateBatch returns its clips on the CPU: each run ends synchronised.
                        const double latency = come::bench::medianSeconds(
                            [&] { come::generateBatch(m, request); }, runs);
                        const auto words = static_cast<int64_t>(
                            m.textEncoder->encode({prompt}).wordMask.sum().item<int64_t>());
                        const double gflop = clipFlops(m.manifest, frames, sampler, words) / 1e9;
                        const double perClip = latency / batch;
                        const auto& c = m.manifest.config.ccdit;
                        std::printf(
                            "| %s | %lld x %lld | %s | %s | %d | %d | %s %d | %.3f | %.1f | %.2f | "
                            "%.1f | %.1f | %.1f%% |\n",
                            s.name.c_str(), static_cast<long long>(c.depth),
                            static_cast<long long>(c.width),
                            come::deviceName(placement.device).c_str(),
                            come::precisionName(placement.dtype).c_str(), t, batch,
                            come::samplerChoiceName(sampler.sampler).c_str(), sampler.steps,
                            latency, 1e3 * perClip, gflop, gflop / perClip, peak,
                            100.0 * gflop / perClip / peak);
                        std::fflush(stdout);
                    }
            }
        }
    }
    const std::string profile = come::bench::option(argc, argv, "profile", "");
    if (!profile.empty()) {
        at::set_num_threads(threads.front());
        const come::LoadedModel m =
            come::loadModelDirectory(subjects.back().dir, {}, placements.front());
        const come::LatentBatchRequest request =
            clipRequest(prompt, frames, batches.front(), samplers.front());
        c10::InferenceMode inference;
        come::generateBatch(m, request);  // warm-up outside the trace
        {
            torch::autograd::profiler::RecordProfile trace(profile);
            come::generateBatch(m, request);
        }
        std::printf("\nprofile of one generation (%s): %s\n", subjects.back().name.c_str(),
                    profile.c_str());
    }
    std::filesystem::remove_all(scratch);
    return 0;
}
