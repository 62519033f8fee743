#pragma once
// Latent consistency distillation (Luo et al. 2023; MotionLCM, Dai et al. 2024) of a packaged
// model's ccDIT into a student that takes the guidance scale as an input. Per clip: a grid point
// t_{n+1} = (n + 1) k - 1 of the consistency grid (diffusion/lcm), a guidance scale w uniform in
// [min, max], noise; the teacher's guided prediction at x_{t_{n+1}} (both branches in one batch,
// v_u + w (v_c - v_u)) takes one DDIM step to t_n (to the clean sample below the grid's lowest
// point); the loss is the masked squared distance between the student's consistency function
// f(x_{t_{n+1}}, t_{n+1}, w) and its own, without gradient and without dropout, at the teacher's
// x_{t_n} (the clean estimate itself at the bottom). The student's own weights as the target
// (Song & Dhariwal 2023: no EMA target needed); the EMA of the trainer is what ships.
#include <torch/torch.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "diffusion/forward_process.hpp"
#include "diffusion/noise_schedule.hpp"
#include "model/ccdit.hpp"
#include "runtime/model_directory.hpp"
#include "text/text_encoder.hpp"
#include "train/stages/motion_batches.hpp"
#include "train/trainer.hpp"

namespace come::stages {

class ConsistencyDistillation {
  public:
    // `teacher`: a loaded model (its ccDIT, MoCMAE and statistics stay frozen); `text`: its
    // text encoder (a caching one in training); `student`: the grid and the guidance range.
    ConsistencyDistillation(const LoadedModel& teacher,
                            std::shared_ptr<const text::TextEncoder> text,
                            const StudentSpec& student);

    torch::Tensor loss(model::CcditImpl& student, const MotionBatch& batch,
                       const std::function<torch::Generator(int64_t)>& generatorOf,
                       torch::Device device);
    // {"loss"} over the centred windows of the first `maxClips` clips with fixed draws.
    train::Values heldOut(model::CcditImpl& student, const MotionClips& data, int64_t maxClips,
                          uint64_t drawSeed, torch::Device device);

    int maxFrames() const;
    int frameMultiple() const;

  private:
    // The student's consistency function f at (x, t) for guidance scales w (B).
    torch::Tensor consistency(model::CcditImpl& net, const text::TextEncoding& cond,
                              const torch::Tensor& latentMask, const torch::Tensor& x,
                              const torch::Tensor& t, const torch::Tensor& w, torch::Device device);

    const LoadedModel& teacher_;
    std::shared_ptr<const text::TextEncoder> text_;
    StudentSpec spec_;
    diffusion::NoiseSchedule schedule_;
    diffusion::PredictionType prediction_;
    std::vector<int64_t> grid_;
    torch::Tensor latentMean_, latentStd_;
    text::TextEncoding empty_;  // the unconditional branch's prompt
};

}  // namespace come::stages
