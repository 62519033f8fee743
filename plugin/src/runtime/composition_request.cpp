#include "runtime/composition_request.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "runtime/request_validation.hpp"

namespace come {

namespace {

std::string segmentName(size_t i) {
    return "segment " + std::to_string(i);
}

void requireClip(const FeatureClip& clip, const char* name) {
    if (clip.frames < 1 || clip.values.size() != static_cast<size_t>(clip.frames) * kFeatureDim)
        throw std::invalid_argument(std::string(name) + ": needs at least one frame of " +
                                    std::to_string(kFeatureDim) + " features");
}

// One segment of `prompt` over the whole request.
CompositionRequest wholeClip(int frames, const std::string& prompt) {
    CompositionRequest r;
    r.frames = frames;
    r.segments.push_back({prompt, 0, frames, std::nullopt});
    r.keep.assign(static_cast<size_t>(frames), 0);
    r.kept = FeatureClip(frames);
    return r;
}

void copyFrames(const FeatureClip& from, int fromFrame, int count, CompositionRequest& into,
                int intoFrame) {
    std::copy(from.frame(fromFrame),
              from.frame(fromFrame) + static_cast<size_t>(count) * kFeatureDim,
              into.kept.frame(intoFrame));
    std::fill(into.keep.begin() + intoFrame, into.keep.begin() + intoFrame + count, 1);
}

}  // namespace

int compositionFrames(float seconds, const char* field) {
    if (!std::isfinite(seconds) || seconds <= 0.0f ||
        seconds > static_cast<float>(kMaxCompositionFrames) / kFps)
        throw std::invalid_argument(std::string(field) + " must be a finite number in (0, " +
                                    std::to_string(kMaxCompositionFrames / kFps) + "] seconds");
    return static_cast<int>(std::lround(seconds * kFps));
}

void validateComposition(const CompositionRequest& r, const GeneratorLimits& limits) {
    if (r.frames < kMinSegmentFrames || r.frames > kMaxCompositionFrames) {
        char got[64];
        std::snprintf(got, sizeof got, "%d frames, %.2f s", r.frames, r.frames / kFps);
        throw std::invalid_argument("composition: the clip must last 1 to 60 s (" +
                                    std::to_string(kMinSegmentFrames) + ".." +
                                    std::to_string(kMaxCompositionFrames) + " frames); got " + got);
    }
    if (r.segments.empty()) throw std::invalid_argument("composition: no segments");
    if (r.segments.size() > static_cast<size_t>(kMaxSegments))
        throw std::invalid_argument("composition: more than " + std::to_string(kMaxSegments) +
                                    " segments");
    int expectedStart = 0;
    for (size_t i = 0; i < r.segments.size(); ++i) {
        const TimelineSegment& s = r.segments[i];
        if (s.prompt.size() > limits.maxPromptBytes)
            throw std::invalid_argument(segmentName(i) + ": prompt is longer than " +
                                        std::to_string(limits.maxPromptBytes) + " bytes");
        if (s.startFrame != expectedStart)
            throw std::invalid_argument(segmentName(i) + ": starts at frame " +
                                        std::to_string(s.startFrame) +
                                        (s.startFrame > expectedStart
                                             ? ", leaving a gap after frame "
                                             : ", overlapping the previous segment before frame ") +
                                        std::to_string(expectedStart));
        if (s.endFrame - s.startFrame < kMinSegmentFrames)
            throw std::invalid_argument(segmentName(i) + ": shorter than 1 s (" +
                                        std::to_string(s.endFrame - s.startFrame) + " frames)");
        if (s.cfgScale)
            requireFiniteIn(*s.cfgScale, 0.0f, kMaxCfgScale, segmentName(i) + ": cfg scale");
        expectedStart = s.endFrame;
    }
    if (expectedStart != r.frames)
        throw std::invalid_argument("composition: the segments end at frame " +
                                    std::to_string(expectedStart) + ", the clip at " +
                                    std::to_string(r.frames));
    if (!r.keep.empty() || r.kept.frames != 0) {
        if (r.keep.size() != static_cast<size_t>(r.frames) || r.kept.frames != r.frames ||
            r.kept.values.size() != static_cast<size_t>(r.frames) * kFeatureDim)
            throw std::invalid_argument("composition: the kept frames must cover the clip's " +
                                        std::to_string(r.frames) + " frames");
        bool anyNew = false;
        for (int f = 0; f < r.frames; ++f) {
            if (!r.keep[static_cast<size_t>(f)]) {
                anyNew = true;
                continue;
            }
            for (int c = 0; c < kFeatureDim; ++c)
                if (!std::isfinite(r.kept.frame(f)[c]))
                    throw std::invalid_argument("composition: kept frame " + std::to_string(f) +
                                                " has a non-finite feature " + std::to_string(c));
        }
        if (!anyNew)
            throw std::invalid_argument("composition: every frame is kept; nothing to make");
    }
    if (r.trajectory) {
        if (!r.keep.empty())
            throw std::invalid_argument(
                "trajectory: applies to a timeline, not to a request with kept frames");
        validateTrajectory(*r.trajectory, static_cast<size_t>(r.frames));
    }
    if (!r.targets.empty() && !r.keep.empty())
        throw std::invalid_argument(
            "targets: apply to a timeline, not to a request with kept frames");
    validateTargets(r.targets, r.frames);
    requireFiniteIn(r.guidance, 0.0f, kMaxGuidance, "guidance");
    requireFiniteIn(r.heading, -kMaxHeading, kMaxHeading, "heading (radians)");
    requireFiniteIn(r.cfgScale, 0.0f, kMaxCfgScale, "cfg scale");
    if (r.steps < 1 || r.steps > kMaxSteps)
        throw std::invalid_argument("steps must be in [1, " + std::to_string(kMaxSteps) + "]");
}

CompositionRequest continuationRequest(const FeatureClip& clip, const std::string& prompt,
                                       float seconds) {
    requireClip(clip, "continuation: the clip");
    const int added = compositionFrames(seconds, "continuation: seconds");
    CompositionRequest r = wholeClip(clip.frames + added, prompt);
    copyFrames(clip, 0, clip.frames, r, 0);
    return r;
}

CompositionRequest inbetweenRequest(const FeatureClip& before, const FeatureClip& after,
                                    const std::string& prompt, float seconds) {
    requireClip(before, "in-between: the first clip");
    requireClip(after, "in-between: the second clip");
    const int between = compositionFrames(seconds, "in-between: seconds");
    CompositionRequest r = wholeClip(before.frames + between + after.frames, prompt);
    copyFrames(before, 0, before.frames, r, 0);
    copyFrames(after, 0, after.frames, r, before.frames + between);
    return r;
}

CompositionRequest spanRequest(const FeatureClip& clip, int startFrame, int endFrame,
                               const std::string& prompt) {
    requireClip(clip, "span: the clip");
    if (startFrame < 0 || endFrame > clip.frames || endFrame - startFrame < 1)
        throw std::invalid_argument("span: frames [" + std::to_string(startFrame) + ", " +
                                    std::to_string(endFrame) + ") are not inside the clip's " +
                                    std::to_string(clip.frames));
    CompositionRequest r = wholeClip(clip.frames, prompt);
    copyFrames(clip, 0, startFrame, r, 0);
    copyFrames(clip, endFrame, clip.frames - endFrame, r, endFrame);
    return r;
}

}  // namespace come
