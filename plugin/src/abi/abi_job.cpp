// Asynchronous generation jobs.
#include <cmath>
#include <limits>

#include "abi/abi_guard.hpp"
#include "abi/abi_handles.hpp"
#include "abi/abi_params.hpp"
#include "abi/abi_strings.hpp"

using namespace come::abi;

namespace {

come::SamplerChoice samplerFromAbi(int32_t sampler) {
    switch (sampler) {
        case COME_SAMPLER_DPMPP_SDE:
            return come::SamplerChoice::kDpmppSde;
        case COME_SAMPLER_DPMPP_ODE:
            return come::SamplerChoice::kDpmppOde;
        case COME_SAMPLER_DDIM:
            return come::SamplerChoice::kDdim;
        case COME_SAMPLER_DDPM:
            return come::SamplerChoice::kDdpm;
        default:
            throw AbiError(COME_ERR_ARG, "params.sampler " + std::to_string(sampler) +
                                             " is not a COME_SAMPLER_* value");
    }
}

void requireFiniteIn(float v, float lo, float hi, const char* field) {
    if (!std::isfinite(v) || v < lo || v > hi)
        throw AbiError(COME_ERR_ARG, std::string("params.") + field +
                                         " must be a finite number in [" + std::to_string(lo) +
                                         ", " + std::to_string(hi) + "]");
}

come::GenerationRequest requestFromParams(const come_generate_params& p,
                                          const come::Generator& generator) {
    come::GenerationRequest r;
    r.prompts = {checkedString(p.prompt, generator.limits().maxPromptBytes, "params.prompt")};
    requireFiniteIn(p.seconds, come::kMinFrames / come::kFps, come::kMaxFrames / come::kFps,
                    "seconds");
    requireFiniteIn(p.cfg_scale, 0.0f, 20.0f, "cfg_scale");
    requireFiniteIn(p.control_scale, 0.0f, 10.0f, "control_scale");
    if (p.steps < 1 || p.steps > 1000)
        throw AbiError(COME_ERR_ARG, "params.steps must be in [1, 1000]");
    r.seconds = p.seconds;
    r.cfgScale = p.cfg_scale;
    r.steps = p.steps;
    r.sampler = samplerFromAbi(p.sampler);
    r.seed = p.seed;
    r.controlScale = p.control_scale;
    if (p.trajectory_frames != 0 || p.trajectory_xyz || p.trajectory_mask) {
        if (p.trajectory_frames < 1 || p.trajectory_frames > come::kMaxFrames)
            throw AbiError(COME_ERR_ARG, "params.trajectory_frames must be in [1, 196]");
        if (!p.trajectory_xyz || !p.trajectory_mask)
            throw AbiError(COME_ERR_ARG,
                           "params.trajectory_xyz and trajectory_mask must both be set");
        if (!generator.hasControlNet())
            throw AbiError(COME_ERR_UNSUPPORTED, "this model has no ControlNet for trajectories");
        come::PelvisTrajectory t;
        for (int32_t i = 0; i < p.trajectory_frames; ++i) {
            const float* xyz = p.trajectory_xyz + 3 * static_cast<size_t>(i);
            const uint8_t m = p.trajectory_mask[i];
            const bool constrained = m != 0;
            if (constrained &&
                !(std::isfinite(xyz[0]) && std::isfinite(xyz[1]) && std::isfinite(xyz[2])))
                throw AbiError(COME_ERR_ARG, "params.trajectory_xyz frame " + std::to_string(i) +
                                                 " is not finite");
            t.positions.emplace_back(xyz[0], xyz[1], xyz[2]);
            t.mask.push_back(m == COME_TRAJECTORY_GUIDE ? come::kTrajectoryGuide
                             : constrained              ? come::kTrajectoryExact
                                                        : 0);
        }
        r.trajectory = std::move(t);
    }
    return r;
}

}  // namespace

extern "C" {

COME_API come_generate_params come_generate_default_params(void) {
    come_generate_params p;
    std::memset(&p, 0, sizeof p);
    p.struct_size = sizeof(come_generate_params);
    p.prompt = "";
    p.seconds = 6.0f;
    p.cfg_scale = 2.5f;
    p.steps = 10;
    p.sampler = COME_SAMPLER_DPMPP_ODE;
    p.seed = 0;
    p.control_scale = 1.0f;
    return p;
}

COME_API come_status come_job_start(come_model* model, const come_generate_params* params,
                                    come_job** out) {
    return abiCall([&]() -> come_status {
        require(out != nullptr, "come_job_start: out is NULL");
        *out = nullptr;
        auto& m = live(model, "model");
        require(params != nullptr, "come_job_start: params is NULL");
        const come_generate_params p = readParams(params, come_generate_default_params(),
                                                  sizeof(come_generate_params), "params");
        auto request = requestFromParams(p, *m.generator);

        auto job = std::make_unique<come_job>();
        job->generator = m.generator;
        come_job* raw = job.get();
        const come_progress_fn progress = p.progress;
        void* userData = p.user_data;
        job->job = std::make_unique<come::Job>(
            [raw, request = std::move(request), progress, userData](come::Job::Context& ctx) {
                auto onStep = [&](int step, int steps) {
                    ctx.setProgress(static_cast<float>(step) / static_cast<float>(steps));
                    if (progress && progress(step, steps, userData) == 0) return false;
                    return !ctx.cancelled();
                };
                raw->result = raw->generator->generate(request, onStep);
            });
        *out = HandleRegistry<come_job>::instance().add(std::move(job));
        return COME_OK;
    });
}

COME_API float come_job_progress(const come_job* job) {
    try {
        return live(job, "job").job->progress();
    } catch (...) {
        statusForCurrentException();
        return -1.0f;
    }
}

COME_API void come_job_cancel(come_job* job) {
    abiCall([&]() -> come_status {
        live(job, "job").job->cancel();
        return COME_OK;
    });
}

COME_API come_status come_job_wait(come_job* job, int32_t timeout_ms) {
    return abiCall([&]() -> come_status {
        auto& j = live(job, "job");
        if (j.job->onWorkerThread())
            throw AbiError(COME_ERR_ARG,
                           "come_job_wait: called from the job's own progress callback, where "
                           "the job cannot finish");
        const auto state = j.job->wait(std::chrono::milliseconds(timeout_ms));
        switch (state) {
            case come::Job::State::kRunning:
                return COME_PENDING;
            case come::Job::State::kDone:
                return COME_OK;
            case come::Job::State::kCancelled:
                throw AbiError(COME_ERR_CANCELLED, "the job was cancelled");
            case come::Job::State::kFailed:
                std::rethrow_exception(j.job->error());
        }
        return COME_ERR_INTERNAL;
    });
}

COME_API come_status come_job_take_clip(come_job* job, come_clip** out) {
    return abiCall([&]() -> come_status {
        require(out != nullptr, "come_job_take_clip: out is NULL");
        *out = nullptr;
        auto& j = live(job, "job");
        if (j.job->state() != come::Job::State::kDone)
            throw AbiError(COME_ERR_ARG,
                           "come_job_take_clip: the job has not finished successfully");
        if (j.taken || j.result.empty())
            throw AbiError(COME_ERR_ARG, "come_job_take_clip: the clip was already taken");
        auto clip = std::make_unique<come_clip>();
        clip->features = std::move(j.result.front().features);
        clip->joints = std::move(j.result.front().joints);
        j.taken = true;
        *out = HandleRegistry<come_clip>::instance().add(std::move(clip));
        return COME_OK;
    });
}

COME_API void come_job_free(come_job* job) {
    abiCall([&]() -> come_status {
        auto& registry = HandleRegistry<come_job>::instance();
        if (registry.contains(job) && job->job->onWorkerThread())
            throw AbiError(COME_ERR_ARG,
                           "come_job_free: called from the job's own progress callback (a job "
                           "cannot join itself); return 0 there to cancel, free it elsewhere");
        auto owned = registry.remove(job);
        if (owned) owned->job->cancel();  // the destructor joins
        return COME_OK;
    });
}

}  // extern "C"
