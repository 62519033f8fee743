#pragma once
// Directing a sequence, as a request: prompts over a timeline of up to 60 s, and frames that are
// given and kept exactly. Continuation, in-betweening and redoing a span of a clip are the same
// request with kept frames; the builders below make them. Torch-free, so every front end can
// build and check one before a model is loaded.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "come/skeleton/humanml3d.hpp"
#include "runtime/generator.hpp"

namespace come {

inline constexpr int kMaxCompositionFrames = 1200;  // 60 s at 20 fps
inline constexpr int kMinSegmentFrames = 20;        // 1 s: five latent steps
inline constexpr int kMaxSegments = 64;

struct TimelineSegment {
    std::string prompt;
    int startFrame = 0;  // [startFrame, endFrame) of the composed clip, 20 fps
    int endFrame = 0;
    std::optional<float> cfgScale;  // the request's when unset
};

struct CompositionRequest {
    int frames = 0;  // the composed clip's length
    // In order, covering [0, frames) with no gap and no overlap, each at least 1 s.
    std::vector<TimelineSegment> segments;
    // Optional: keep[f] != 0 takes frame f as given, kept.frame(f) (real 263-dim features);
    // either both empty or both `frames` long.
    std::vector<uint8_t> keep;
    FeatureClip kept;
    // Optional, for a request without kept frames: a pelvis path over the composed clip (20
    // fps, up to `frames` entries). Guidance steers the motion towards its constrained frames;
    // its kTrajectoryExact frames are then met exactly in x and z by the root path fit
    // (model/root_path_fit) over the whole clip; the ControlNet does not steer a composition
    // (its windows start away from the origin it was trained at).
    std::optional<PelvisTrajectory> trajectory;
    // Optional, for a request without kept frames, as for single clips: joint targets (frames
    // of the composed clip), sampling-time guidance towards them and the trajectory (0 .. 2;
    // 0: off), and planted feet held after the fit (skeleton/foot_pinning). Kept frames must
    // come out exactly: requests with them take no targets, and are not pinned.
    std::vector<JointTarget> targets;
    float guidance = 1.0f;
    bool pinFeet = true;
    float cfgScale = 2.5f;
    int steps = 10;
    SamplerChoice sampler = kDefaultSampler;
    uint64_t seed = 0;
    // The composed clip's start heading (radians about +Y; come/skeleton/heading): its joints
    // are its features' turned by it, the trajectory and world targets turned into its own
    // frame first. A continuation, in-between or redone span takes its kept clip's.
    float heading = 0.0f;
};

// Throws std::invalid_argument naming the first field out of range (segment i's prompt, start,
// end, cfg; the kept frames; the sampling numbers, in the ranges single clips have).
void validateComposition(const CompositionRequest& request, const GeneratorLimits& limits = {});

// Frames for `seconds` at 20 fps (rounded); throws naming `field` unless finite and positive.
int compositionFrames(float seconds, const char* field);

// `clip` followed by `seconds` more of `prompt`; every frame of `clip` kept.
CompositionRequest continuationRequest(const FeatureClip& clip, const std::string& prompt,
                                       float seconds);
// `before`, `seconds` of `prompt`, then `after`; both clips kept. A pose is a one-frame clip.
CompositionRequest inbetweenRequest(const FeatureClip& before, const FeatureClip& after,
                                    const std::string& prompt, float seconds);
// `clip` with frames [startFrame, endFrame) made anew from `prompt`, the rest kept.
CompositionRequest spanRequest(const FeatureClip& clip, int startFrame, int endFrame,
                               const std::string& prompt);

}  // namespace come
