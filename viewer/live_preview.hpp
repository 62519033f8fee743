#pragma once
// Live mode: the motion follows every edit of the prompt and the sampling settings. Each change
// starts a short preview (the model's distilled student at its default steps where it ships one,
// else DDIM at 3 steps, which stays close to the full 10-step clip on the shipped model),
// cancelling the preview still running. A full Generate
// is never cancelled: the preview waits for it. Everything runs on the session's worker thread;
// the UI thread only compares requests, so no frame waits on the model.
#include <string>

#include "generation_session.hpp"

namespace come::viewer {

// Every field of a request that changes its clip, as one comparable string.
std::string requestKey(const GenerationRequest& request);

class LivePreview {
  public:
    bool enabled = false;
    int steps = 3;
    SamplerChoice sampler = SamplerChoice::kDdim;

    // The preview made of the panel's request: this mode's sampler and steps, one sample.
    GenerationRequest previewOf(GenerationRequest request) const;
    // Called every frame (and after every scripted edit) with the panel's request: starts its
    // preview when it differs from the one shown or being made, first cancelling a preview still
    // running. Returns a message when the preview could not start (reported once per request).
    std::string update(GenerationSession& session, const GenerationRequest& request);
    // The session's job has ended and been polled: whether it was a preview. A cancelled preview
    // is forgotten, so the request of the moment is made next.
    bool jobEnded(bool cancelled);
    // A full generation of `request` was started: no preview of the same settings replaces it.
    void markShown(const GenerationRequest& request) { key_ = requestKey(previewOf(request)); }
    bool previewRunning() const { return running_; }
    int previewsShown() const { return shown_; }
    int previewsCancelled() const { return cancelled_; }

  private:
    std::string key_;  // the request shown or being made
    bool running_ = false;
    int shown_ = 0, cancelled_ = 0;
};

}  // namespace come::viewer
