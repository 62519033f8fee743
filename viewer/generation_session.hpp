#pragma once
// The viewer's link to come::Generator: the loaded model (or the reason there is none) and at
// most one running come::Job. The UI thread only polls; the job's thread never touches GL.
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "runtime/composition_request.hpp"
#include "runtime/generator.hpp"
#include "runtime/job.hpp"

namespace come::viewer {

class GenerationSession {
  public:
    // Loads the model now on `compute`; a failure is kept as the reason Generate is unavailable.
    void loadModel(const std::string& dir, const ComputeOptions& compute = {});
    // Loads the same model again on another device or precision in the background (the viewer
    // keeps drawing); the loaded model stays in use until the new one is in. Refused while a
    // job or another reload runs, or without a model.
    void reloadOn(const ComputeOptions& compute);
    bool reloading() const { return reload_ != nullptr; }
    // Swaps in a finished reload; returns what became of it once it ends ("model on cuda:0
    // (float16)", or why it stays where it was), nullopt otherwise. Called every frame.
    std::optional<std::string> pollReload();
    // Blocks until a reload ends (scripts' "wait"); its outcome as pollReload's.
    std::optional<std::string> waitForReload();
    const ComputeOptions& compute() const { return compute_; }
    bool hasModel() const { return generator_ != nullptr; }
    const std::string& unavailableReason() const { return reason_; }
    const Generator* generator() const { return generator_.get(); }
    std::shared_ptr<const Generator> sharedGenerator() const { return generator_; }

    // Starts a job; throws when a job is running or no model is loaded (the message says why).
    void start(const GenerationRequest& request);
    // The same for a composition (a timeline, an extension, an in-between, a span redone): its
    // one clip comes out of poll().
    void startComposition(const CompositionRequest& request);
    bool running() const;
    float progress() const { return job_ ? job_->progress() : 0.0f; }
    void cancel();
    // Once the job has finished: its clips (and clears it); nullopt while running or idle.
    // A failed or cancelled job yields an empty vector and sets lastError().
    std::optional<std::vector<GeneratedClip>> poll();
    // Blocks until the running job ends (scripts' "wait").
    void waitForJob();
    const std::string& lastError() const { return lastError_; }

  private:
    using Work = std::function<std::vector<GeneratedClip>(const Generator&, const StepCallback&)>;
    void startJob(const char* what, Work work);

    std::shared_ptr<const Generator> generator_;
    std::string modelDir_;
    ComputeOptions compute_;
    std::unique_ptr<Job> reload_;
    ComputeOptions reloadCompute_;
    std::shared_ptr<std::shared_ptr<const Generator>> reloaded_;
    std::string reason_ = "no model loaded (start with --model DIR)";
    std::unique_ptr<Job> job_;
    std::shared_ptr<std::vector<GeneratedClip>> result_;
    std::string lastError_;
};

}  // namespace come::viewer
