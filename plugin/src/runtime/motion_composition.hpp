#pragma once
// A CompositionRequest sampled in one denoising pass over one latent canvas (one token per
// 4 frames) that may be far longer than the ccDIT's 49-token window:
//  - each segment is seen through windows of at most 49 tokens that reach a few tokens into its
//    neighbours; at every step all windows are denoised as one guided batch, each with its own
//    prompt and CFG, and the canvas takes their weighted mean where they overlap, so the
//    windows agree at every step and a transition is a gradual change of prompt;
//  - kept frames are encoded by the MoCMAE (each run of them on its own, so no token sees
//    frames that are still to be made) and their tokens held by the sampler (re-noised to each
//    step's level: diffusion::KnownSample), except a margin where the run ends;
//  - the canvas is decoded in overlapping windows and cross-faded; the kept frames are then
//    pasted back exactly, and the made frames next to them shifted by the decoder's error on
//    the kept neighbour, fading out, so position and velocity stay continuous at the seam.
// A timeline's trajectory and joint targets steer it by sampling-time guidance through the
// canvas decoder (runtime/constraint_guidance); the trajectory's exact frames are then met by
// the root path fit over the whole composed clip.
// Only the unknown frames and a few seconds of kept context around them are sampled. The
// features are heading-relative per frame (root velocities in the root's own frame), so a window
// needs no re-canonicalisation and long clips do not drift from composing windows.
#include "diffusion/sampler.hpp"
#include "runtime/composition_request.hpp"
#include "runtime/generator.hpp"
#include "runtime/model_directory.hpp"

namespace come {

struct ComposedMotion {
    FeatureClip features;          // real features, request.frames rows
    std::vector<int> transitions;  // the frames where a segment starts (after the first)
    std::vector<std::vector<std::string>> unknownWords;  // per segment
};

// The request must have passed validateComposition.
ComposedMotion composeMotion(const LoadedModel& model, const CompositionRequest& request,
                             const diffusion::StepCallback& onStep = {});

}  // namespace come
