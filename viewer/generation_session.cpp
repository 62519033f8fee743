#include "generation_session.hpp"

#include <chrono>
#include <stdexcept>

#include "runtime/compute_device.hpp"
#include "runtime/request_validation.hpp"

namespace come::viewer {

void GenerationSession::loadModel(const std::string& dir, const ComputeOptions& compute) {
    modelDir_ = dir;
    compute_ = compute;
    try {
        generator_ = Generator::load(dir, {}, compute);
        reason_.clear();
    } catch (const std::exception& e) {
        generator_.reset();
        reason_ = std::string("model not loaded: ") + e.what();
    }
}

void GenerationSession::reloadOn(const ComputeOptions& compute) {
    if (!generator_) throw std::runtime_error("device: " + reason_);
    if (running()) throw std::runtime_error("device: wait for the generation to finish");
    if (reloading()) throw std::runtime_error("device: the model is already being moved");
    resolveCompute(compute);  // an unknown or unavailable device is refused here, not later
    auto loaded = std::make_shared<std::shared_ptr<const Generator>>();
    reloaded_ = loaded;
    reloadCompute_ = compute;
    lastError_.clear();
    const std::string dir = modelDir_;
    reload_ = std::make_unique<Job>(
        [dir, compute, loaded](Job::Context&) { *loaded = Generator::load(dir, {}, compute); });
}

std::optional<std::string> GenerationSession::pollReload() {
    if (!reload_ || reload_->state() == Job::State::kRunning) return std::nullopt;
    std::string outcome;
    if (reload_->state() == Job::State::kDone && *reloaded_) {
        generator_ = *reloaded_;
        compute_ = reloadCompute_;
        outcome = "model on " + generator_->device() + " (" + generator_->precision() + ")";
    } else {
        outcome = "the model stays on " + generator_->device() + ": ";
        try {
            if (auto error = reload_->error()) std::rethrow_exception(error);
            outcome += "it could not be moved";
        } catch (const std::exception& e) {
            outcome += e.what();
        }
        lastError_ = outcome;
    }
    reload_.reset();
    reloaded_.reset();
    return outcome;
}

std::optional<std::string> GenerationSession::waitForReload() {
    if (reload_) reload_->wait(std::chrono::milliseconds(-1));
    return pollReload();
}

void GenerationSession::start(const GenerationRequest& request) {
    if (generator_) validateRequest(request, *generator_);  // refused here, not on the worker
    startJob("generate", [request](const Generator& generator, const StepCallback& onStep) {
        return generator.generate(request, onStep);
    });
}

void GenerationSession::startComposition(const CompositionRequest& request) {
    if (generator_) validateComposition(request, generator_->limits());
    startJob("compose", [request](const Generator& generator, const StepCallback& onStep) {
        return std::vector<GeneratedClip>{generator.compose(request, onStep)};
    });
}

void GenerationSession::startJob(const char* what, Work work) {
    const std::string name = what;
    if (!generator_) throw std::runtime_error(name + ": " + reason_);
    if (reloading()) throw std::runtime_error(name + ": the model is being moved to a device");
    if (running()) throw std::runtime_error(name + ": a generation is already running");
    job_.reset();
    auto generator = generator_;
    auto result = std::make_shared<std::vector<GeneratedClip>>();
    result_ = result;
    lastError_.clear();
    job_ =
        std::make_unique<Job>([generator, work = std::move(work), result](Job::Context& context) {
            *result = work(*generator, [&context](int step, int steps) {
                context.setProgress(steps > 0 ? float(step) / float(steps) : 0.0f);
                return !context.cancelled();
            });
            context.setProgress(1.0f);
        });
}

bool GenerationSession::running() const {
    return job_ && job_->state() == Job::State::kRunning;
}

void GenerationSession::cancel() {
    if (job_) job_->cancel();
}

std::optional<std::vector<GeneratedClip>> GenerationSession::poll() {
    if (!job_ || running()) return std::nullopt;
    const Job::State state = job_->state();
    std::vector<GeneratedClip> clips;
    if (state == Job::State::kDone) {
        clips = std::move(*result_);
    } else if (state == Job::State::kCancelled) {
        lastError_ = "cancelled";
    } else {
        try {
            if (auto error = job_->error()) std::rethrow_exception(error);
            lastError_ = "generation failed";
        } catch (const Cancelled&) {
            lastError_ = "cancelled";
        } catch (const std::exception& e) {
            lastError_ = e.what();
        }
    }
    job_.reset();
    result_.reset();
    return clips;
}

void GenerationSession::waitForJob() {
    if (job_) job_->wait(std::chrono::milliseconds(-1));
}

}  // namespace come::viewer
