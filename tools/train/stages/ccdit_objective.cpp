#include "train/stages/ccdit_objective.hpp"

#include <algorithm>
#include <utility>

#include "diffusion/forward_process.hpp"
#include "train/rng_state.hpp"
#include "train/stages/ccdit_stage.hpp"
#include "train/stages/diffusion_sample.hpp"

namespace come::stages {

CcditObjective::CcditObjective(model::MoCmae mocmae, std::shared_ptr<const text::TextEncoder> text,
                               model::CcditConfig config, const LatentStats& latentStats,
                               const diffusion::NoiseScheduleConfig& schedule)
    : mocmae_(std::move(mocmae)),
      text_(std::move(text)),
      config_(std::move(config)),
      schedule_(schedule),
      prediction_(diffusion::parsePredictionType(config_.target)) {
    const int64_t channels = config_.latentDim;
    latentMean_ = torch::tensor(latentStats.mean).view({1, 1, channels});
    latentStd_ = torch::tensor(latentStats.std).view({1, 1, channels});
    snrTable_ = schedule_.snrTable().to(torch::kFloat);
}

torch::Tensor CcditObjective::loss(model::CcditImpl& net, const MotionBatch& b,
                                   const std::function<torch::Generator(int64_t)>& generatorOf,
                                   double dropProbability, torch::Device device,
                                   torch::Tensor* plainMse) {
    torch::Tensor z, latentMask;
    {
        torch::NoGradGuard noGrad;
        const auto enc = mocmae_->encode(b.x, b.frameMask);
        latentMask = enc.latentMask;
        z = (enc.mean - latentMean_) / latentStd_ * latentMask.unsqueeze(-1).to(torch::kFloat);
    }
    const DiffusionSample d =
        drawDiffusion(generatorOf, z, b.captions, config_, schedule_, prediction_, dropProbability);
    const text::TextEncoding cond = text_->encode(d.prompts);
    const auto pred =
        net.forward(d.noisy.to(device), d.timesteps.to(device), cond.sentence.to(device),
                    cond.words.to(device), cond.wordMask.to(device), latentMask.to(device));
    const auto m = latentMask.unsqueeze(-1).to(torch::kFloat).to(device);
    const auto perClip = ((pred - d.target.to(device)).pow(2) * m).sum({1, 2}) /
                         (m.sum({1, 2}) * double(config_.latentDim));
    const auto w = diffusionLossWeights(config_, snrTable_.index_select(0, d.timesteps)).to(device);
    if (plainMse) *plainMse = perClip.mean().detach();
    return (w * perClip).mean();
}

train::Values CcditObjective::heldOut(model::CcditImpl& net, const MotionClips& data,
                                      int64_t maxClips, uint64_t drawSeed, torch::Device device) {
    torch::NoGradGuard noGrad;
    double loss = 0.0, mse = 0.0;
    int64_t batches = 0;
    for (int64_t begin = 0; begin < std::min(data.size(), maxClips); begin += 32) {
        std::vector<int64_t> idx;
        for (int64_t i = begin; i < std::min(data.size(), begin + 32); ++i) idx.push_back(i);
        const MotionBatch b = evaluationBatch(data, idx, maxFrames(), frameMultiple());
        torch::Tensor m;
        loss += this->loss(
                        net, b,
                        [&](int64_t i) { return train::makeCpuGenerator(drawSeed + begin + i); },
                        0.0, device, &m)
                    .item<double>();
        mse += m.item<double>();
        ++batches;
    }
    return train::Values{{"loss", loss / batches}, {"mse", mse / batches}};
}

}  // namespace come::stages
