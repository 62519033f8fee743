#pragma once
// The ccDIT's training objective, shared by `come train ccdit` and `come train finetune`: the
// frozen MoCMAE encodes each crop to its posterior mean, standardised by the latent statistics;
// the frozen text encoder encodes the (possibly dropped) captions; the loss is the
// Stable-Min-SNR weighted MSE of the prediction over valid latent tokens (ccdit_stage.hpp).
#include <torch/torch.h>

#include <cstdint>
#include <functional>
#include <memory>

#include "diffusion/forward_process.hpp"
#include "diffusion/noise_schedule.hpp"
#include "model/ccdit.hpp"
#include "model/mocmae.hpp"
#include "runtime/model_directory.hpp"
#include "text/text_encoder.hpp"
#include "train/stages/motion_batches.hpp"
#include "train/trainer.hpp"

namespace come::stages {

class CcditObjective {
  public:
    CcditObjective(model::MoCmae mocmae, std::shared_ptr<const text::TextEncoder> text,
                   model::CcditConfig config, const LatentStats& latentStats,
                   const diffusion::NoiseScheduleConfig& schedule);

    // The weighted loss of one batch; `generatorOf(i)` is clip i's random stream. `plainMse`
    // (optional) receives the unweighted MSE.
    torch::Tensor loss(model::CcditImpl& net, const MotionBatch& batch,
                       const std::function<torch::Generator(int64_t)>& generatorOf,
                       double dropProbability, torch::Device device,
                       torch::Tensor* plainMse = nullptr);

    // {"loss", "mse"} over the centred windows of the first `maxClips` clips with fixed draws
    // (seeded by `drawSeed` and position only), so numbers are comparable across runs and models.
    train::Values heldOut(model::CcditImpl& net, const MotionClips& data, int64_t maxClips,
                          uint64_t drawSeed, torch::Device device);

    int maxFrames() const { return static_cast<int>(mocmae_->config().maxFrames); }
    int frameMultiple() const { return 1 << mocmae_->config().downsampleLayers; }

  private:
    model::MoCmae mocmae_;
    std::shared_ptr<const text::TextEncoder> text_;
    model::CcditConfig config_;
    torch::Tensor latentMean_, latentStd_, snrTable_;
    diffusion::NoiseSchedule schedule_;
    diffusion::PredictionType prediction_;
};

}  // namespace come::stages
