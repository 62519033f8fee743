#pragma once
// come.hpp: a header-only C++17 wrapper over the C ABI (come.h) with RAII handles and exceptions.
// It adds no symbols to libcome: engines written in C++ get ownership and errors for free while
// the binary interface stays the C one. It throws come::api::Error; a module built without
// exceptions uses come.h directly.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "come/come.h"

namespace come::api {

// A failed call: the status and the library's message.
class Error : public std::runtime_error {
  public:
    Error(come_status status, const std::string& message)
        : std::runtime_error(message), status_(status) {}
    come_status status() const { return status_; }

  private:
    come_status status_;
};

inline void check(come_status status) {
    if (status < 0) throw Error(status, come_last_error());
}

namespace detail {
template <typename T, void (*Free)(T*)>
struct Deleter {
    void operator()(T* p) const { Free(p); }
};
// An integer getter's value; its negative failure value becomes an Error.
template <typename Int>
Int checked(Int value) {
    if (value < 0) throw Error(static_cast<come_status>(value), come_last_error());
    return value;
}
// A float getter's value; its -1.0f failure value becomes an Error.
inline float checkedFloat(float value) {
    if (value < 0.0f) throw Error(COME_ERR_ARG, come_last_error());
    return value;
}
// Size-query-then-copy pattern of the ABI's bulk accessors.
template <typename Value, typename Handle, typename Copy>
std::vector<Value> copyAll(const Handle* handle, Copy copy) {
    const int64_t needed = checked(copy(handle, nullptr, 0));
    std::vector<Value> out(static_cast<size_t>(needed));
    checked(copy(handle, out.data(), needed));
    return out;
}
// Size-query-then-copy for strings.
template <typename Copy>
std::string copyString(Copy copy) {
    const int64_t needed = checked(copy(nullptr, 0));
    std::string out(static_cast<size_t>(needed), '\0');
    checked(copy(out.data(), needed));
    out.resize(static_cast<size_t>(needed - 1));
    return out;
}
}  // namespace detail

// Generation parameters in this header's layout, with the library's defaults.
inline come_generate_params generateParams() {
    come_generate_params p;
    check(come_generate_params_init(&p, sizeof p));
    return p;
}
inline come_retarget_params retargetParams() {
    come_retarget_params p;
    check(come_retarget_params_init(&p, sizeof p));
    return p;
}
inline come_model_load_params modelLoadParams() {
    come_model_load_params p;
    check(come_model_load_params_init(&p, sizeof p));
    return p;
}

// Composition (1.4): come_compose_params with the library's defaults.
inline come_compose_params composeParams() {
    come_compose_params p;
    check(come_compose_params_init(&p, sizeof p));
    return p;
}

class Clip {
  public:
    explicit Clip(come_clip* clip) : clip_(clip) {}
    static Clip loadFeatures(const std::string& npyPath) {
        come_clip* c = nullptr;
        check(come_clip_load_features(npyPath.c_str(), &c));
        return Clip(c);
    }
    int frames() const { return detail::checked(come_clip_frames(clip_.get())); }
    float fps() const { return detail::checkedFloat(come_clip_fps(clip_.get())); }
    std::vector<float> joints() const {
        return detail::copyAll<float>(clip_.get(), come_clip_copy_joints);
    }
    std::vector<float> features() const {
        return detail::copyAll<float>(clip_.get(), come_clip_copy_features);
    }
    void exportTo(const std::string& path, const come_character* character = nullptr,
                  const come_retarget_params* params = nullptr) const {
        const come_retarget_params defaults = retargetParams();
        check(come_clip_export(clip_.get(), character, params ? params : &defaults, path.c_str()));
    }
    // A composed timeline's segment starts (frames after the first segment's); empty otherwise.
    std::vector<int32_t> transitions() const {
        const int32_t count = detail::checked(come_clip_transition_count(clip_.get()));
        std::vector<int32_t> frames;
        for (int32_t i = 0; i < count; ++i)
            frames.push_back(come_clip_transition_frame(clip_.get(), i));
        return frames;
    }
    // The 22 targets of a keyframe pose: this clip's frame clipFrame struck at `frame` of the
    // clip to generate (come_generate_params.targets).
    std::vector<come_joint_target> poseTargets(int32_t clipFrame, int32_t frame,
                                               float weight = 1.0f,
                                               int32_t space = COME_SPACE_BODY) const {
        const int64_t count = detail::checked(
            come_pose_targets(clip_.get(), clipFrame, frame, weight, space, nullptr, 0));
        std::vector<come_joint_target> targets(static_cast<size_t>(count));
        detail::checked(
            come_pose_targets(clip_.get(), clipFrame, frame, weight, space, targets.data(), count));
        return targets;
    }
    const come_clip* get() const { return clip_.get(); }

  private:
    std::unique_ptr<come_clip, detail::Deleter<come_clip, come_clip_free>> clip_;
};

class Job {
  public:
    explicit Job(come_job* job) : job_(job) {}
    float progress() const { return detail::checkedFloat(come_job_progress(job_.get())); }
    void cancel() { come_job_cancel(job_.get()); }
    // True when finished; false on timeout; throws on failure or cancellation.
    bool wait(std::chrono::milliseconds timeout = std::chrono::milliseconds(-1)) {
        const come_status s = come_job_wait(job_.get(), static_cast<int32_t>(timeout.count()));
        if (s == COME_PENDING) return false;
        check(s);
        return true;
    }
    Clip takeClip() {
        come_clip* c = nullptr;
        check(come_job_take_clip(job_.get(), &c));
        return Clip(c);
    }
    // Every clip of a finished job, prompt-major (prompt i / samples, sample i % samples).
    std::vector<Clip> takeClips() {
        const int32_t count = detail::checked(come_job_clip_count(job_.get()));
        std::vector<Clip> clips;
        for (int32_t i = 0; i < count; ++i) {
            come_clip* c = nullptr;
            check(come_job_take_clip_at(job_.get(), i, &c));
            clips.emplace_back(c);
        }
        return clips;
    }

  private:
    std::unique_ptr<come_job, detail::Deleter<come_job, come_job_free>> job_;
};

class Model {
  public:
    explicit Model(const std::string& dir, const come_model_load_params* params = nullptr) {
        come_model* m = nullptr;
        check(come_model_load_with_params(dir.c_str(), params, &m));
        model_.reset(m);
    }
    bool hasControlNet() const {
        return detail::checked(come_model_has_controlnet(model_.get())) != 0;
    }
    // The distilled student's default step count for COME_SAMPLER_LCM, 0 without one (1.6).
    int studentSteps() const {
        int32_t steps = 0;
        return detail::checked(
                   come_model_student(model_.get(), &steps, nullptr, nullptr, nullptr)) != 0
                   ? steps
                   : 0;
    }
    std::string name() const {
        return detail::copyString(
            [&](char* dst, int64_t cap) { return come_model_name(model_.get(), dst, cap); });
    }
    std::string description() const {
        return detail::copyString(
            [&](char* dst, int64_t cap) { return come_model_description(model_.get(), dst, cap); });
    }
    std::string device() const {  // "cpu", "cuda:0", ...
        return detail::copyString(
            [&](char* dst, int64_t cap) { return come_model_device(model_.get(), dst, cap); });
    }
    std::string precision() const {  // "float32", "float16", "bfloat16"
        return detail::copyString(
            [&](char* dst, int64_t cap) { return come_model_precision(model_.get(), dst, cap); });
    }
    float minSeconds() const { return detail::checkedFloat(come_model_min_seconds(model_.get())); }
    float maxSeconds() const { return detail::checkedFloat(come_model_max_seconds(model_.get())); }
    float fps() const { return detail::checkedFloat(come_model_fps(model_.get())); }
    int maxClipsPerJob() const {
        return detail::checked(come_model_max_clips_per_job(model_.get()));
    }
    std::vector<std::string> jointNames() const {
        const int32_t count = detail::checked(come_model_joint_count(model_.get()));
        std::vector<std::string> names;
        for (int32_t j = 0; j < count; ++j)
            names.push_back(detail::copyString([&](char* dst, int64_t cap) {
                return come_model_joint_name(model_.get(), j, dst, cap);
            }));
        return names;
    }
    std::vector<int32_t> jointParents() const {
        return detail::copyAll<int32_t>(model_.get(), come_model_copy_joint_parents);
    }
    std::vector<std::string> examplePrompts() const {
        const int32_t count = detail::checked(come_model_example_prompt_count(model_.get()));
        std::vector<std::string> prompts;
        for (int32_t i = 0; i < count; ++i)
            prompts.push_back(detail::copyString([&](char* dst, int64_t cap) {
                return come_model_example_prompt(model_.get(), i, dst, cap);
            }));
        return prompts;
    }
    struct NearestCaptions {
        std::vector<std::string> captions;  // most similar first
        std::vector<float> similarities;
        bool familiar = true;  // the prompt is like the model's training data
    };
    NearestCaptions nearestCaptions(const std::string& prompt, int32_t count = 3) const {
        NearestCaptions out;
        std::vector<float> similarities(static_cast<size_t>(count > 0 ? count : 0));
        int32_t familiar = 1;
        const std::string lines = detail::copyString([&](char* dst, int64_t cap) {
            return come_model_nearest_captions(model_.get(), prompt.c_str(), count, dst, cap,
                                               similarities.data(), &familiar);
        });
        for (size_t begin = 0; !lines.empty() && begin <= lines.size();) {
            const size_t end = std::min(lines.find('\n', begin), lines.size());
            out.captions.push_back(lines.substr(begin, end - begin));
            begin = end + 1;
        }
        similarities.resize(out.captions.size());
        out.similarities = std::move(similarities);
        out.familiar = familiar != 0;
        return out;
    }
    Job start(const come_generate_params& params) {
        come_job* j = nullptr;
        check(come_job_start(model_.get(), &params, &j));
        return Job(j);
    }
    // Every clip of the request, generated on the calling thread.
    std::vector<Clip> generateAll(const come_generate_params& params) {
        const int32_t capacity = detail::checked(come_model_max_clips_per_job(model_.get()));
        std::vector<come_clip*> raw(static_cast<size_t>(capacity), nullptr);
        int32_t count = 0;
        check(come_generate(model_.get(), &params, raw.data(), capacity, &count));
        std::vector<Clip> clips;
        for (int32_t i = 0; i < count; ++i) clips.emplace_back(raw[static_cast<size_t>(i)]);
        return clips;
    }
    // The request's first clip, generated on the calling thread.
    Clip generate(const come_generate_params& params) {
        return std::move(generateAll(params).front());
    }
    // Composition jobs of one clip (params from composeParams(); the clips are copied).
    Job startTimeline(const come_compose_params& params) {
        come_job* j = nullptr;
        check(come_timeline_start(model_.get(), &params, &j));
        return Job(j);
    }
    Job startExtend(const Clip& clip, const come_compose_params& params) {
        come_job* j = nullptr;
        check(come_extend_start(model_.get(), clip.get(), &params, &j));
        return Job(j);
    }
    Job startInbetween(const Clip& first, const Clip& second, const come_compose_params& params) {
        come_job* j = nullptr;
        check(come_inbetween_start(model_.get(), first.get(), second.get(), &params, &j));
        return Job(j);
    }
    Job startRedoSpan(const Clip& clip, float startSeconds, float endSeconds,
                      const come_compose_params& params) {
        come_job* j = nullptr;
        check(
            come_redo_span_start(model_.get(), clip.get(), startSeconds, endSeconds, &params, &j));
        return Job(j);
    }
    come_model* get() const { return model_.get(); }

  private:
    std::unique_ptr<come_model, detail::Deleter<come_model, come_model_free>> model_;
};

}  // namespace come::api
