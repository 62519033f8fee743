#include "train/stages/diffusion_sample.hpp"

namespace come::stages {

DiffusionSample drawDiffusion(const std::function<torch::Generator(int64_t)>& generatorOf,
                              const torch::Tensor& z, const std::vector<std::string>& captions,
                              const model::CcditConfig& config,
                              const diffusion::NoiseSchedule& schedule,
                              diffusion::PredictionType prediction, double dropProbability) {
    const int64_t batch = z.size(0), tokens = z.size(1);
    DiffusionSample s;
    s.prompts = captions;
    std::vector<int64_t> ts;
    std::vector<torch::Tensor> noise;
    for (int64_t i = 0; i < batch; ++i) {
        torch::Generator g = generatorOf(i);
        if (torch::rand({1}, g).item<double>() < dropProbability) s.prompts[size_t(i)].clear();
        ts.push_back(torch::randint(0, config.numTrainTimesteps, {1}, g).item<int64_t>());
        // Always the full length, so a clip's noise does not depend on its batch's longest clip.
        noise.push_back(
            torch::randn({config.maxLatentTokens, config.latentDim}, g).narrow(0, 0, tokens));
        s.generators.push_back(g);
    }
    s.timesteps = torch::tensor(ts, torch::kLong);
    s.noise = torch::stack(noise);
    s.noisy = diffusion::qSample(schedule, z, s.noise, s.timesteps);
    s.target = diffusion::trainingTarget(prediction, schedule, z, s.noise, s.timesteps);
    return s;
}

}  // namespace come::stages
