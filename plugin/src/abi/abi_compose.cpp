// Composition (1.4): timelines, continuation, in-betweening and spans made anew, as jobs of one
// clip. The runtime checks the request (come::validateComposition); here only what is needed to
// read the caller's memory safely (NULLs, string lengths, the segment array's size).
#include <cmath>
#include <cstddef>
#include <cstring>
#include <functional>

#include "abi/abi_guard.hpp"
#include "abi/abi_handles.hpp"
#include "abi/abi_job_start.hpp"
#include "abi/abi_params.hpp"
#include "abi/abi_strings.hpp"
#include "runtime/composition_request.hpp"
#include "runtime/request_validation.hpp"

using namespace come::abi;

namespace {

static_assert(sizeof(come_compose_params) == COME_COMPOSE_PARAMS_V2_SIZE);
static_assert(offsetof(come_compose_params, targets) == COME_COMPOSE_PARAMS_V1_SIZE);
static_assert(sizeof(come_timeline_segment) == COME_TIMELINE_SEGMENT_SIZE);
constexpr std::initializer_list<uint32_t> kComposeParamsSizes = {COME_COMPOSE_PARAMS_V1_SIZE,
                                                                 COME_COMPOSE_PARAMS_V2_SIZE};

come_compose_params composeDefaults() {
    come_compose_params p;
    std::memset(&p, 0, sizeof p);
    p.struct_size = sizeof(come_compose_params);
    p.prompt = "";
    p.seconds = 3.0f;
    p.cfg_scale = 2.5f;
    p.steps = 10;
    p.sampler = COME_SAMPLER_DPMPP_ODE;
    p.guidance = 1.0f;
    p.pin_feet = 1;
    return p;
}

// Frames of seconds at 20 fps; a value that is not a finite time is refused naming the field.
int framesOf(float seconds, const std::string& field) {
    if (!std::isfinite(seconds) || seconds < 0.0f || seconds > 3600.0f)
        throw AbiError(COME_ERR_ARG, field + " must be a finite time in seconds (got " +
                                         std::to_string(seconds) + ")");
    return static_cast<int>(std::lround(seconds * come::kFps));
}

come::CompositionRequest timelineFrom(const come_compose_params& p,
                                      const come::Generator& generator) {
    if (p.segment_count < 1 || p.segment_count > come::kMaxSegments)
        throw AbiError(COME_ERR_ARG, "params.segment_count " + std::to_string(p.segment_count) +
                                         " is not in 1.." + std::to_string(come::kMaxSegments));
    require(p.segments != nullptr,
            "params.segments is NULL with segment_count " + std::to_string(p.segment_count));
    come::CompositionRequest r;
    for (int32_t i = 0; i < p.segment_count; ++i) {
        const come_timeline_segment& s = p.segments[i];
        const std::string at = "params.segments[" + std::to_string(i) + "]";
        come::TimelineSegment segment;
        segment.prompt =
            checkedString(s.prompt, generator.limits().maxPromptBytes, (at + ".prompt").c_str());
        segment.startFrame = framesOf(s.start_seconds, at + ".start_seconds");
        segment.endFrame = framesOf(s.end_seconds, at + ".end_seconds");
        if (!(s.cfg_scale < 0.0f)) segment.cfgScale = s.cfg_scale;  // NaN is refused later
        r.segments.push_back(std::move(segment));
    }
    r.frames = r.segments.back().endFrame;
    r.trajectory = trajectoryFromParams(p.trajectory_xyz, p.trajectory_mask, p.trajectory_frames,
                                        come::kMaxCompositionFrames);
    r.targets = targetsFromParams(p.targets, p.target_count);
    return r;
}

// Kept-frame requests take no trajectory or targets (the runtime refuses them; here the fields
// are named).
void requireNoTimelineConstraints(const come_compose_params& p) {
    if (p.trajectory_frames != 0 || p.trajectory_xyz || p.trajectory_mask)
        throw AbiError(COME_ERR_ARG,
                       "params.trajectory_*: a trajectory applies to come_timeline_start only");
    if (p.target_count != 0 || p.targets)
        throw AbiError(COME_ERR_ARG,
                       "params.targets: joint targets apply to come_timeline_start only");
}

std::string promptOf(const come_compose_params& p, const come::Generator& generator) {
    return checkedString(p.prompt, generator.limits().maxPromptBytes, "params.prompt");
}

using RequestBuilder =
    std::function<come::CompositionRequest(const come_compose_params&, const come::Generator&)>;

come_status startComposition(come_model* model, const come_compose_params* params, come_job** out,
                             const char* what, const RequestBuilder& build) {
    return abiCall([&]() -> come_status {
        require(out != nullptr, std::string(what) + ": out is NULL");
        *out = nullptr;
        auto job = std::make_unique<come_job>();
        job->generator = live(model, "model")->generator;
        require(params != nullptr, std::string(what) + ": params is NULL");
        const come_compose_params p =
            readParams(params, composeDefaults(), kComposeParamsSizes, "params");
        come::CompositionRequest request = build(p, *job->generator);
        request.cfgScale = p.cfg_scale;
        request.steps = p.steps;
        request.sampler = come::samplerChoiceAt(p.sampler);
        request.seed = p.seed;
        request.guidance = p.guidance;
        request.pinFeet = p.pin_feet != 0;
        come::validateComposition(request, job->generator->limits());
        come::validateSampler(request.sampler, request.steps, *job->generator);
        startWorker(job.get(), p.progress, p.user_data,
                    [request = std::move(request)](const come::Generator& generator,
                                                   const come::StepCallback& onStep) {
                        return std::vector<come::GeneratedClip>{generator.compose(request, onStep)};
                    });
        *out = HandleRegistry<come_job>::instance().add(std::move(job));
        return COME_OK;
    });
}

}  // namespace

extern "C" {

COME_API come_status come_compose_params_init(come_compose_params* params, uint32_t size) {
    return abiCall([&]() -> come_status {
        initParams(params, size, composeDefaults(), kComposeParamsSizes,
                   "come_compose_params_init");
        return COME_OK;
    });
}

COME_API come_status come_timeline_start(come_model* model, const come_compose_params* params,
                                         come_job** out) {
    return startComposition(model, params, out, "come_timeline_start", timelineFrom);
}

COME_API come_status come_extend_start(come_model* model, const come_clip* clip,
                                       const come_compose_params* params, come_job** out) {
    return startComposition(model, params, out, "come_extend_start",
                            [&](const come_compose_params& p, const come::Generator& generator) {
                                requireNoTimelineConstraints(p);
                                const auto kept = live(clip, "clip");
                                auto r = come::continuationRequest(
                                    kept->features, promptOf(p, generator), p.seconds);
                                r.heading = kept->heading;
                                return r;
                            });
}

COME_API come_status come_inbetween_start(come_model* model, const come_clip* first,
                                          const come_clip* second,
                                          const come_compose_params* params, come_job** out) {
    return startComposition(model, params, out, "come_inbetween_start",
                            [&](const come_compose_params& p, const come::Generator& generator) {
                                requireNoTimelineConstraints(p);
                                const auto before = live(first, "first");
                                auto r = come::inbetweenRequest(before->features,
                                                                live(second, "second")->features,
                                                                promptOf(p, generator), p.seconds);
                                r.heading = before->heading;
                                return r;
                            });
}

COME_API come_status come_redo_span_start(come_model* model, const come_clip* clip,
                                          float start_seconds, float end_seconds,
                                          const come_compose_params* params, come_job** out) {
    return startComposition(model, params, out, "come_redo_span_start",
                            [&](const come_compose_params& p, const come::Generator& generator) {
                                requireNoTimelineConstraints(p);
                                const auto kept = live(clip, "clip");
                                auto r = come::spanRequest(
                                    kept->features, framesOf(start_seconds, "start_seconds"),
                                    framesOf(end_seconds, "end_seconds"), promptOf(p, generator));
                                r.heading = kept->heading;
                                return r;
                            });
}

COME_API int32_t come_clip_transition_count(const come_clip* clip) {
    return abiCall([&]() -> come_status {
        return static_cast<int32_t>(live(clip, "clip")->transitions.size());
    });
}

COME_API int32_t come_clip_transition_frame(const come_clip* clip, int32_t index) {
    try {
        clearLastError();
        const auto c = live(clip, "clip");
        if (index < 0 || static_cast<size_t>(index) >= c->transitions.size()) return -1;
        return c->transitions[static_cast<size_t>(index)];
    } catch (...) {
        statusForCurrentException();
        return -1;
    }
}

}  // extern "C"
