#pragma once
// come.hpp: a header-only C++17 wrapper over the C ABI (come.h) with RAII handles and exceptions.
// It adds no symbols to libcome: engines written in C++ get ownership and errors for free while
// the binary interface stays the C one.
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
// Size-query-then-copy pattern of the ABI's bulk accessors.
template <typename Handle, typename Copy>
std::vector<float> copyFloats(const Handle* handle, Copy copy) {
    const int64_t needed = copy(handle, nullptr, 0);
    if (needed < 0) throw Error(static_cast<come_status>(needed), come_last_error());
    std::vector<float> out(static_cast<size_t>(needed));
    const int64_t got = copy(handle, out.data(), needed);
    if (got < 0) throw Error(static_cast<come_status>(got), come_last_error());
    return out;
}
}  // namespace detail

class Clip {
  public:
    explicit Clip(come_clip* clip) : clip_(clip) {}
    static Clip loadFeatures(const std::string& npyPath) {
        come_clip* c = nullptr;
        check(come_clip_load_features(npyPath.c_str(), &c));
        return Clip(c);
    }
    int frames() const { return come_clip_frames(clip_.get()); }
    float fps() const { return come_clip_fps(clip_.get()); }
    std::vector<float> joints() const {
        return detail::copyFloats(clip_.get(), come_clip_copy_joints);
    }
    std::vector<float> features() const {
        return detail::copyFloats(clip_.get(), come_clip_copy_features);
    }
    void exportTo(const std::string& path, const come_character* character = nullptr,
                  const come_retarget_params* params = nullptr) const {
        const come_retarget_params defaults = come_retarget_default_params();
        check(come_clip_export(clip_.get(), character, params ? params : &defaults, path.c_str()));
    }
    const come_clip* get() const { return clip_.get(); }

  private:
    std::unique_ptr<come_clip, detail::Deleter<come_clip, come_clip_free>> clip_;
};

class Job {
  public:
    explicit Job(come_job* job) : job_(job) {}
    float progress() const { return come_job_progress(job_.get()); }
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

  private:
    std::unique_ptr<come_job, detail::Deleter<come_job, come_job_free>> job_;
};

class Model {
  public:
    explicit Model(const std::string& dir) {
        come_model* m = nullptr;
        check(come_model_load(dir.c_str(), &m));
        model_.reset(m);
    }
    bool hasControlNet() const { return come_model_has_controlnet(model_.get()) != 0; }
    Job start(const come_generate_params& params) {
        come_job* j = nullptr;
        check(come_job_start(model_.get(), &params, &j));
        return Job(j);
    }
    Clip generate(const come_generate_params& params) {
        Job job = start(params);
        job.wait();
        return job.takeClip();
    }

  private:
    std::unique_ptr<come_model, detail::Deleter<come_model, come_model_free>> model_;
};

}  // namespace come::api
