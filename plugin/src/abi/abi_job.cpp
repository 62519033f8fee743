// Generation: asynchronous jobs, their clips, and the synchronous come_generate.
#include <chrono>
#include <cstddef>
#include <cstring>

#include "abi/abi_guard.hpp"
#include "abi/abi_handles.hpp"
#include "abi/abi_job_start.hpp"
#include "abi/abi_log.hpp"
#include "abi/abi_params.hpp"
#include "abi/abi_strings.hpp"
#include "runtime/request_validation.hpp"

using namespace come::abi;

namespace {

static_assert(sizeof(come_generate_params) == COME_GENERATE_PARAMS_V4_SIZE);
static_assert(offsetof(come_generate_params, heading_mode) == COME_GENERATE_PARAMS_V3_SIZE);
static_assert(offsetof(come_generate_params, targets) == COME_GENERATE_PARAMS_V2_SIZE);
static_assert(sizeof(come_joint_target) == COME_JOINT_TARGET_SIZE);
static_assert(sizeof(come_generate_params_v1) == COME_GENERATE_PARAMS_V1_SIZE);
static_assert(offsetof(come_generate_params, prompts) == COME_GENERATE_PARAMS_V1_SIZE);
// The ABI's sampler numbers are the runtime's order (come::kSamplerChoices).
static_assert(come::kSamplerChoices[COME_SAMPLER_DPMPP_SDE] == come::SamplerChoice::kDpmppSde &&
              come::kSamplerChoices[COME_SAMPLER_DPMPP_ODE] == come::SamplerChoice::kDpmppOde &&
              come::kSamplerChoices[COME_SAMPLER_DDIM] == come::SamplerChoice::kDdim &&
              come::kSamplerChoices[COME_SAMPLER_DDPM] == come::SamplerChoice::kDdpm &&
              come::kSamplerChoices[COME_SAMPLER_LCM] == come::SamplerChoice::kLcm);

constexpr std::initializer_list<uint32_t> kGenerateParamsSizes = {
    COME_GENERATE_PARAMS_V1_SIZE, COME_GENERATE_PARAMS_V2_SIZE, COME_GENERATE_PARAMS_V3_SIZE,
    COME_GENERATE_PARAMS_V4_SIZE};

come_generate_params generateDefaults() {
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
    p.samples_per_prompt = 1;
    p.guidance = 1.0f;
    p.pin_feet = 1;
    p.heading_mode = COME_HEADING_AUTO;
    p.heading = 0.0f;
    return p;
}

// The caller's struct as a request; the ranges are come::validateRequest's, checked once there.
// Only what is needed to read the caller's memory safely is checked here (NULLs, string
// lengths, array sizes).
come::GenerationRequest requestFromParams(const come_generate_params& p,
                                          const come::Generator& generator) {
    const size_t maxPrompt = generator.limits().maxPromptBytes;
    const int maxClips = generator.limits().maxBatch;
    come::GenerationRequest r;
    if (p.prompt_count == 0) {
        r.prompts = {checkedString(p.prompt, maxPrompt, "params.prompt")};
    } else {
        if (p.prompt_count < 0 || p.prompt_count > maxClips)
            throw AbiError(COME_ERR_ARG, "params.prompt_count " + std::to_string(p.prompt_count) +
                                             " is not in 0.." + std::to_string(maxClips));
        require(p.prompts != nullptr,
                "params.prompts is NULL with prompt_count " + std::to_string(p.prompt_count));
        for (int32_t i = 0; i < p.prompt_count; ++i)
            r.prompts.push_back(checkedString(
                p.prompts[i], maxPrompt, ("params.prompts[" + std::to_string(i) + "]").c_str()));
    }
    r.samplesPerPrompt = p.samples_per_prompt;
    r.seconds = p.seconds;
    r.cfgScale = p.cfg_scale;
    r.steps = p.steps;
    r.sampler = come::samplerChoiceAt(p.sampler);
    r.seed = p.seed;
    r.controlScale = p.control_scale;
    r.trajectory = trajectoryFromParams(p.trajectory_xyz, p.trajectory_mask, p.trajectory_frames,
                                        come::kMaxFrames);
    r.targets = targetsFromParams(p.targets, p.target_count);
    r.guidance = p.guidance;
    r.pinFeet = p.pin_feet != 0;
    if (p.heading_mode != COME_HEADING_AUTO && p.heading_mode != COME_HEADING_FIXED)
        throw AbiError(COME_ERR_ARG, "params.heading_mode " + std::to_string(p.heading_mode) +
                                         " is not COME_HEADING_AUTO or COME_HEADING_FIXED");
    r.headingChoice = p.heading_mode == COME_HEADING_AUTO ? come::HeadingChoice::kAuto
                                                          : come::HeadingChoice::kFixed;
    r.heading = p.heading;
    come::validateRequest(r, generator);
    return r;
}

come::GenerationRequest requestFor(const come_model* model, const come_generate_params* params,
                                   std::shared_ptr<const come::Generator>& generator) {
    generator = live(model, "model")->generator;
    require(params != nullptr, "params is NULL");
    come_generate_params p = readParams(params, generateDefaults(), kGenerateParamsSizes, "params");
    if (params->struct_size < COME_GENERATE_PARAMS_V4_SIZE) {
        // Hosts built before 1.8 read joints that start facing +Z, as their features do.
        p.heading_mode = COME_HEADING_FIXED;
        p.heading = 0.0f;
    }
    return requestFromParams(p, *generator);
}

void logGenerated(const come::Generator& generator, const std::vector<come::GeneratedClip>& clips,
                  double seconds) {
    if (!logEnabled(COME_LOG_WARNING)) return;
    for (const auto& clip : clips) {
        if (clip.sample != 0) continue;
        if (!clip.unknownWords.empty()) {
            std::string words;
            for (const auto& w : clip.unknownWords) words += (words.empty() ? "" : " ") + w;
            logMessage(COME_LOG_WARNING,
                       "words the model does not know in \"" + clip.prompt + "\": " + words);
        }
        const std::string unfamiliar =
            come::unfamiliarPromptWarning(generator.familiarity(clip.prompt, 3));
        if (!unfamiliar.empty())
            logMessage(COME_LOG_WARNING, "\"" + clip.prompt + "\": " + unfamiliar);
    }
    if (clips.empty() || !logEnabled(COME_LOG_INFO)) return;
    logMessage(COME_LOG_INFO, "generated " + std::to_string(clips.size()) + " clip(s) of " +
                                  std::to_string(clips.front().features.frames) + " frames in " +
                                  std::to_string(seconds) + " s");
}

std::vector<come::GeneratedClip> generateLogged(const come::Generator& generator,
                                                const come::GenerationRequest& request,
                                                const come::StepCallback& onStep) {
    TorchWarningsToLog torchWarnings;
    const auto start = std::chrono::steady_clock::now();
    auto clips = generator.generate(request, onStep);
    logGenerated(generator, clips,
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    return clips;
}

std::unique_ptr<come_clip> clipOf(come::GeneratedClip&& generated) {
    auto clip = std::make_unique<come_clip>();
    clip->features = std::move(generated.features);
    clip->joints = std::move(generated.joints);
    clip->heading = generated.heading;
    clip->transitions = std::move(generated.transitions);
    return clip;
}

}  // namespace

extern "C" {

COME_API come_generate_params_v1 come_generate_default_params(void) {
    const come_generate_params all = generateDefaults();
    come_generate_params_v1 p;
    std::memcpy(&p, &all, sizeof p);
    p.struct_size = sizeof p;
    return p;
}

COME_API come_status come_generate_params_init(come_generate_params* params, uint32_t size) {
    return abiCall([&]() -> come_status {
        initParams(params, size, generateDefaults(), kGenerateParamsSizes,
                   "come_generate_params_init");
        return COME_OK;
    });
}

COME_API come_status come_job_start(come_model* model, const come_generate_params* params,
                                    come_job** out) {
    return abiCall([&]() -> come_status {
        require(out != nullptr, "come_job_start: out is NULL");
        *out = nullptr;
        auto job = std::make_unique<come_job>();
        auto request = requestFor(model, params, job->generator);
        startWorker(job.get(), params->progress, params->user_data,
                    [request = std::move(request)](const come::Generator& generator,
                                                   const come::StepCallback& onStep) {
                        return generateLogged(generator, request, onStep);
                    });
        *out = HandleRegistry<come_job>::instance().add(std::move(job));
        return COME_OK;
    });
}

COME_API float come_job_progress(const come_job* job) {
    try {
        clearLastError();
        return live(job, "job")->job->progress();
    } catch (...) {
        statusForCurrentException();
        return -1.0f;
    }
}

COME_API void come_job_cancel(come_job* job) {
    abiCall([&]() -> come_status {
        live(job, "job")->job->cancel();
        return COME_OK;
    });
}

COME_API come_status come_job_wait(come_job* job, int32_t timeout_ms) {
    return abiCall([&]() -> come_status {
        const auto j = live(job, "job");
        if (j->job->onWorkerThread())
            throw AbiError(COME_ERR_ARG,
                           "come_job_wait: called from the job's own progress callback, where "
                           "the job cannot finish");
        const auto state = j->job->wait(std::chrono::milliseconds(timeout_ms));
        switch (state) {
            case come::Job::State::kRunning:
                return COME_PENDING;
            case come::Job::State::kDone:
                return COME_OK;
            case come::Job::State::kCancelled:
                throw AbiError(COME_ERR_CANCELLED, "the job was cancelled");
            case come::Job::State::kFailed:
                std::rethrow_exception(j->job->error());
        }
        return COME_ERR_INTERNAL;
    });
}

COME_API int32_t come_job_clip_count(const come_job* job) {
    return abiCall([&]() -> come_status {
        const auto j = live(job, "job");
        if (j->job->state() != come::Job::State::kDone)
            throw AbiError(COME_ERR_ARG,
                           "come_job_clip_count: the job has not finished successfully");
        return static_cast<int32_t>(j->result.size());
    });
}

COME_API come_status come_job_take_clip_at(come_job* job, int32_t index, come_clip** out) {
    return abiCall([&]() -> come_status {
        require(out != nullptr, "come_job_take_clip: out is NULL");
        *out = nullptr;
        const auto j = live(job, "job");
        if (j->job->state() != come::Job::State::kDone)
            throw AbiError(COME_ERR_ARG,
                           "come_job_take_clip: the job has not finished successfully");
        std::lock_guard<std::mutex> lock(j->takeMutex);
        if (index < 0 || static_cast<size_t>(index) >= j->result.size())
            throw AbiError(COME_ERR_ARG, "come_job_take_clip: clip " + std::to_string(index) +
                                             " is not in 0.." +
                                             std::to_string(j->result.size() - 1));
        if (j->taken[static_cast<size_t>(index)])
            throw AbiError(COME_ERR_ARG, "come_job_take_clip: clip " + std::to_string(index) +
                                             " was already taken");
        auto clip = clipOf(std::move(j->result[static_cast<size_t>(index)]));
        j->taken[static_cast<size_t>(index)] = true;
        *out = HandleRegistry<come_clip>::instance().add(std::move(clip));
        return COME_OK;
    });
}

COME_API come_status come_job_take_clip(come_job* job, come_clip** out) {
    return come_job_take_clip_at(job, 0, out);
}

COME_API void come_job_free(come_job* job) {
    abiCall([&]() -> come_status {
        auto& registry = HandleRegistry<come_job>::instance();
        std::shared_ptr<come_job> held;
        try {
            held = registry.get(job, "job");
        } catch (const AbiError&) {
            return COME_OK;  // NULL, foreign or already freed: nothing to do
        }
        if (held->job->onWorkerThread())
            throw AbiError(COME_ERR_ARG,
                           "come_job_free: called from the job's own progress callback (a job "
                           "cannot join itself); return 0 there to cancel, free it elsewhere");
        // Stop the worker first, with the handle still live: a free racing this one on another
        // thread waits too, and after either returns the progress callback is never called
        // again. Threads inside other calls keep the object until they return.
        held->job->cancel();
        held->job->wait(std::chrono::milliseconds(-1));
        registry.remove(job);  // nullptr when a racing free removed it first
        return COME_OK;
    });
}

COME_API come_status come_generate(come_model* model, const come_generate_params* params,
                                   come_clip** clips, int32_t clip_capacity, int32_t* clip_count) {
    return abiCall([&]() -> come_status {
        require(clip_count != nullptr, "come_generate: clip_count is NULL");
        *clip_count = 0;
        require(clips != nullptr, "come_generate: clips is NULL");
        std::shared_ptr<const come::Generator> generator;
        const auto request = requestFor(model, params, generator);
        const int64_t needed =
            static_cast<int64_t>(request.prompts.size()) * request.samplesPerPrompt;
        if (clip_capacity < needed)
            throw AbiError(COME_ERR_ARG, "come_generate: clip_capacity " +
                                             std::to_string(clip_capacity) + " is below the " +
                                             std::to_string(needed) + " clips of the request");
        const come_progress_fn progress = params->progress;
        void* userData = params->user_data;
        auto generated = generateLogged(*generator, request, [&](int step, int steps) {
            return !progress || progress(step, steps, userData) != 0;
        });
        std::vector<std::unique_ptr<come_clip>> owned;
        for (auto& g : generated) owned.push_back(clipOf(std::move(g)));
        for (size_t i = 0; i < owned.size(); ++i)
            clips[i] = HandleRegistry<come_clip>::instance().add(std::move(owned[i]));
        *clip_count = static_cast<int32_t>(owned.size());
        return COME_OK;
    });
}

}  // extern "C"
