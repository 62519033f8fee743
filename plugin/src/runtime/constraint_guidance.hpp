#pragma once
// Constraint guidance at sampling time (OmniControl, Xie et al. 2024; GMD, Karunratanakul et al.
// 2023): at each guided step the clean latent the network predicts is decoded by the MoCMAE
// decoder, the distance of the decoded joints to their targets is measured in metres, and the
// latent is moved down that error's gradient before the sampler uses it. The network (with the
// ControlNet) keeps the motion realistic; guidance makes it reach where it was asked to.
//
// The step is Polyak's for a least-squares error (the step that would reach zero error if the
// decoder were linear), scaled by `strength` and capped, so that it needs no tuning per
// constraint type, clip length or latent scale. Rows without targets are left as predicted.
#include <torch/torch.h>

#include <functional>

#include "diffusion/forward_process.hpp"
#include "diffusion/sampler.hpp"
#include "runtime/model_directory.hpp"

namespace come {

// What the decoded joints should reach, at the frame rate: (B, T, 22, 3) positions in metres
// and weights >= 0 per axis (0: free), in the clip's global frame and in the body's own frame
// (TargetSpace::kBody: x, z relative to the pelvis in its heading, y the height). Either pair may
// be undefined.
struct JointTargets {
    torch::Tensor positions, weights;
    torch::Tensor bodyPositions, bodyWeights;
    bool empty() const;
};

// features (B, T, 263) real -> the joints (B, T, 22, 3) in the body's own frame: the
// rotation-invariant positions of HumanML3D, the pelvis at (0, height, 0).
torch::Tensor bodyJointsFromFeatures(const torch::Tensor& features);

struct GuidanceSettings {
    float strength = 1.0f;  // fraction of the Polyak step; 0 turns guidance off
    int iterations = 4;     // gradient steps per guided denoising step
    // Gradient steps on the sampled latent before it is decoded: the sampler's last update
    // mixes the last predictions, so the guided one is not exactly what comes out. At most this
    // many: they stop at `tolerance` (16 left the pelvis 12 cm off paths unlike the data, 128
    // a zig-zag started along its first leg 5 cm).
    int finalIterations = 256;
    // Largest change per step, as the root mean square over a clip's latent (which is
    // standardised to unit variance): a far target is approached over several steps.
    float maxStep = 1.0f;
    // A clip is not moved further once its targets' root mean square error per constrained
    // coordinate (metres; targetError's square root) is below this: guidance stops dragging a
    // motion that already reaches where it was asked. 0: every iteration runs.
    float tolerance = 0.03f;
};

// Per clip (B): the weighted mean squared distance (m^2) of the joints of `features`
// (B, T, 263, real units) to the targets, both spaces together.
torch::Tensor targetError(const torch::Tensor& features, const JointTargets& targets);

// Standardised latents (B, N, C) -> real features (B, T, 263), differentiably (a clip batch's
// masked decoder, or a composition's windowed canvas decoder).
using LatentDecoder = std::function<torch::Tensor(const torch::Tensor& z)>;

// The model's decoder over batches with these masks (copied so that autograd may use them).
LatentDecoder maskedDecoder(const LoadedModel& model, const torch::Tensor& latentMask,
                            const torch::Tensor& frameMask);

// `denoiser` guided towards `targets`. `latentMask` (B, N) and `frameMask` (B, T) as
// decodeLatents takes them; `prediction` is the network's prediction type. Runs under
// InferenceMode too (the gradient is taken in a scope of its own); needs the model loaded outside
// InferenceMode (its weights must be usable by autograd).
diffusion::Denoiser guideTowardTargets(diffusion::Denoiser denoiser, const LoadedModel& model,
                                       const JointTargets& targets, const torch::Tensor& latentMask,
                                       const torch::Tensor& frameMask,
                                       diffusion::PredictionType prediction,
                                       const GuidanceSettings& settings = {});

// `denoiser` guided towards `targets` (B, T = the frames `decode` gives) through `decode`.
diffusion::Denoiser guideTowardTargets(diffusion::Denoiser denoiser, const LoadedModel& model,
                                       LatentDecoder decode, const JointTargets& targets,
                                       diffusion::PredictionType prediction,
                                       const GuidanceSettings& settings = {});

// `iterations` capped Polyak steps of clean standardised latents `z0` (B, N, C) towards the
// targets: what the guided denoiser applies to each prediction (settings.iterations) and
// generation to the sampled latent (settings.finalIterations).
torch::Tensor moveTowardTargets(const LoadedModel& model, const torch::Tensor& z0,
                                const JointTargets& targets, const torch::Tensor& latentMask,
                                const torch::Tensor& frameMask, const GuidanceSettings& settings,
                                int iterations);
// The same through any decoder.
torch::Tensor moveTowardTargets(const LatentDecoder& decode, const torch::Tensor& z0,
                                const JointTargets& targets, const GuidanceSettings& settings,
                                int iterations);

}  // namespace come
