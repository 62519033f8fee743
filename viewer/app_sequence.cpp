// The viewer's sequence actions: the timeline track's edits and the compositions it starts
// (come::Generator::compose, through the generation session's one job).
#include <cmath>
#include <stdexcept>

#include "app.hpp"
#include "come/skeleton/atomic_file.hpp"

namespace come::viewer {

void App::addSegment(const std::string& prompt, float seconds) {
    sequence_.add(prompt, seconds);
    selectedSegment_ = int(sequence_.segments().size()) - 1;
}

void App::removeSegment(size_t index) {
    sequence_.remove(index);
    selectedSegment_ = std::min(selectedSegment_, int(sequence_.segments().size()) - 1);
}

void App::resizeSegment(size_t index, float seconds) {
    sequence_.resize(index, seconds);
}

void App::setSegmentPrompt(size_t index, const std::string& prompt) {
    sequence_.setPrompt(index, prompt);
}

void App::saveSequence(const std::string& path) {
    writeFileAtomically(path, formatTimeline(sequence_.timeline()));
    status_ = "wrote " + path;
}

void App::openSequence(const std::string& path) {
    sequence_.setTimeline(readTimeline(
        path, generation_.hasModel() ? generation_.generator()->limits() : GeneratorLimits{}));
    selectedSegment_ = sequence_.empty() ? -1 : 0;
    status_ = "opened " + path;
}

const FeatureClip& App::currentFeatures(const char* what) const {
    const MotionTake* take = currentTake();
    if (!take) throw std::runtime_error(std::string(what) + ": no clip loaded");
    if (!take->features)
        throw std::runtime_error(std::string(what) +
                                 ": the current clip has joints only (open a feature .npy or "
                                 "generate one)");
    return *take->features;
}

void App::startComposition(const CompositionRequest& base, const std::string& what) {
    CompositionRequest request = base;
    request.cfgScale = cfg_;
    request.steps = steps_;
    request.sampler = samplerChoiceAt(sampler_);
    request.seed = seed_;
    if (live_.previewRunning()) {  // the preview gives way first, as for Generate
        generation_.cancel();
        pendingStart_ = [this, request, what] { startComposition(request, what); };
        status_ = what + "...";
        return;
    }
    generation_.startComposition(request);
    live_.markShown(buildRequest());  // no preview of the same settings replaces the result
    status_ = what + "...";
}

void App::composeSequence() {
    CompositionRequest request = timelineRequest(sequence_.timeline());
    // The drawn path and the constraints panel's targets, as for a single clip: guided towards,
    // the path then met by the root path fit over the whole clip, planted feet held.
    if (useTrajectory_ && !trajectory_.empty())
        request.trajectory = trajectory_.constraint(request.frames);
    request.targets = targetsWithin(request.frames);
    request.guidance = guidance_;
    request.pinFeet = pinFeet_;
    startComposition(request, "composing");
}

void App::regenerateSegment(size_t index) {
    const Timeline timeline = sequence_.timeline();
    if (index >= timeline.segments.size())
        throw std::runtime_error("regenerate: no segment " + std::to_string(index));
    const FeatureClip& clip = currentFeatures("regenerate");
    if (clip.frames != timeline.frames)
        throw std::runtime_error("regenerate: the current clip (" + std::to_string(clip.frames) +
                                 " frames) is not the track's (" + std::to_string(timeline.frames) +
                                 "): compose it first");
    const TimelineSegment& s = timeline.segments[index];
    CompositionRequest request = spanRequest(clip, s.startFrame, s.endFrame, s.prompt);
    request.segments[0].cfgScale = s.cfgScale;
    request.heading = currentTake()->heading;
    startComposition(request, "regenerating segment " + std::to_string(index + 1));
}

void App::extendCurrent(float seconds) {
    CompositionRequest request = continuationRequest(currentFeatures("extend"), prompt_, seconds);
    request.heading = currentTake()->heading;
    startComposition(request, "extending");
}

void App::inbetweenTakes(size_t first, size_t second, float seconds) {
    if (first >= takes_.size() || second >= takes_.size() || first == second)
        throw std::runtime_error("in-between: needs two different samples of the " +
                                 std::to_string(takes_.size()) + " shown");
    if (!takes_[first].features || !takes_[second].features)
        throw std::runtime_error("in-between: both samples need features");
    CompositionRequest request =
        inbetweenRequest(*takes_[first].features, *takes_[second].features, prompt_, seconds);
    request.heading = takes_[first].heading;
    startComposition(request, "in-betweening");
}

void App::redoSpan(float startSeconds, float endSeconds) {
    if (!std::isfinite(startSeconds) || !std::isfinite(endSeconds))
        throw std::runtime_error("redo span: the times must be finite");
    CompositionRequest request =
        spanRequest(currentFeatures("redo span"), int(std::lround(startSeconds * kFps)),
                    int(std::lround(endSeconds * kFps)), prompt_);
    request.heading = currentTake()->heading;
    startComposition(request, "redoing the span");
}

}  // namespace come::viewer
