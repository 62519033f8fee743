#include "sequence_track.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace come::viewer {

float SequenceTrack::totalSeconds() const {
    return startOf(segments_.size());
}

float SequenceTrack::startOf(size_t i) const {
    float t = 0.0f;
    for (size_t k = 0; k < std::min(i, segments_.size()); ++k) t += segments_[k].seconds;
    return t;
}

const SequenceTrack::Segment& SequenceTrack::at(size_t i, const char* what) const {
    if (i >= segments_.size())
        throw std::runtime_error(std::string(what) + ": no segment " + std::to_string(i) +
                                 " (the track has " + std::to_string(segments_.size()) + ")");
    return segments_[i];
}

void SequenceTrack::add(const std::string& prompt, float seconds) {
    const float room = kMaxSeconds - totalSeconds();
    if (room < kMinSeconds) throw std::runtime_error("sequence: the track is full (60 s)");
    if (!std::isfinite(seconds)) throw std::runtime_error("sequence: the length must be finite");
    const float length = std::round(std::clamp(seconds, kMinSeconds, room) * kFps) / kFps;
    segments_.push_back({prompt, length, std::nullopt});
}

void SequenceTrack::remove(size_t i) {
    at(i, "sequence");
    segments_.erase(segments_.begin() + static_cast<std::ptrdiff_t>(i));
}

void SequenceTrack::setPrompt(size_t i, const std::string& prompt) {
    at(i, "sequence");
    segments_[i].prompt = prompt;
}

float SequenceTrack::resize(size_t i, float seconds) {
    at(i, "sequence");
    if (!std::isfinite(seconds)) throw std::runtime_error("sequence: the length must be finite");
    const float room = kMaxSeconds - (totalSeconds() - segments_[i].seconds);
    // Whole frames, so that the track and the clip it makes agree.
    segments_[i].seconds = std::round(std::clamp(seconds, kMinSeconds, room) * kFps) / kFps;
    return segments_[i].seconds;
}

Timeline SequenceTrack::timeline() const {
    if (segments_.empty()) throw std::runtime_error("sequence: the track has no segment");
    Timeline t;
    int frame = 0;
    for (const Segment& s : segments_) {
        const int end = frame + static_cast<int>(std::lround(s.seconds * kFps));
        t.segments.push_back({s.prompt, frame, end, s.cfgScale});
        frame = end;
    }
    t.frames = frame;
    return t;
}

void SequenceTrack::setTimeline(const Timeline& timeline) {
    std::vector<Segment> segments;
    for (const TimelineSegment& s : timeline.segments)
        segments.push_back({s.prompt, float(s.endFrame - s.startFrame) / kFps, s.cfgScale});
    segments_ = std::move(segments);
}

}  // namespace come::viewer
