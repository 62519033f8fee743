#pragma once
// Reference sampler trajectories in the format of ../shared/golden/diffusion/*.json (recorded
// from diffusers with a closed-form toy model). Parsing validates every field it uses and bounds
// sizes; errors name the file and the field.
#include <torch/torch.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "diffusion/sampler_config.hpp"

namespace come::diffusion {

// v = (a * x) * cos(t / b) + c * sin(t / d): tensor arithmetic in the run's dtype, the cos/sin
// factors as float64 scalars.
struct ToyModelParams {
    double a = 0.5, b = 1000.0, c = 0.1, d = 100.0;
    torch::Tensor operator()(const torch::Tensor& x, double t) const;
};

struct GoldenNoise {
    at::ScalarType dtype = torch::kFloat32;
    torch::Tensor values;  // in `dtype`
};

struct GoldenStep {
    int index = 0;
    double timestep = 0.0;
    std::optional<double> sigma, sigmaNext;
    torch::Tensor modelInput, modelOutput, x0Pred, prevSample;  // float64
    std::optional<int> solverOrder;
    std::vector<GoldenNoise> noise;
};

struct GoldenTrajectory {
    at::ScalarType dtype = torch::kFloat64;
    std::vector<GoldenStep> steps;
    torch::Tensor finalSample;
};

struct GoldenRun {
    std::string path;  // "file.json: runs[i] (label)" for messages
    std::string label;
    std::string schedulerClass;
    SamplerConfig config;
    std::vector<double> timesteps;
    std::vector<double> sigmas;  // empty when the file has none
    double initNoiseSigma = 1.0;
    torch::Tensor initialNoise, initialSample;  // float64
    GoldenTrajectory main;
    std::optional<GoldenTrajectory> float32;
    std::vector<double> variances;  // DDPM 'fixed_small' per step, when present
};

struct GoldenSamplerFile {
    std::string name;
    std::vector<int64_t> sampleShape;
    ToyModelParams toyModel;
    std::vector<GoldenRun> runs;
};

GoldenSamplerFile parseGoldenSamplerFile(const nlohmann::json& document, const std::string& name);
// Reads (at most 256 MiB) and parses a file; JSON syntax errors are reported with the file name.
nlohmann::json readJsonFile(const std::filesystem::path& path);

}  // namespace come::diffusion
