#pragma once
// The prompts of a composed clip over time, as the viewer's timeline track edits them: segments
// in order, each a prompt and a length, adding up to at most 60 s. The track gives the
// runtime's Timeline (what `come generate --timeline` reads) and is saved and opened as its file.
#include <optional>
#include <string>
#include <vector>

#include "runtime/timeline_file.hpp"

namespace come::viewer {

class SequenceTrack {
  public:
    struct Segment {
        std::string prompt;
        float seconds = 3.0f;
        std::optional<float> cfgScale;
    };
    static constexpr float kMinSeconds = float(kMinSegmentFrames) / kFps;      // 1 s
    static constexpr float kMaxSeconds = float(kMaxCompositionFrames) / kFps;  // 60 s

    const std::vector<Segment>& segments() const { return segments_; }
    bool empty() const { return segments_.empty(); }
    float totalSeconds() const;
    // Start of segment i in seconds (i == size(): the end).
    float startOf(size_t i) const;

    // Appends a segment (its length cut to what fits); throws when the track is full.
    void add(const std::string& prompt, float seconds);
    void remove(size_t i);  // throws for an index outside the track
    void setPrompt(size_t i, const std::string& prompt);
    // Segment i's new length, clamped to 1 s .. what the 60 s leave; returns the length set.
    float resize(size_t i, float seconds);
    void clear() { segments_.clear(); }

    // Segments in frames; throws when the track is empty.
    Timeline timeline() const;
    void setTimeline(const Timeline& timeline);

  private:
    const Segment& at(size_t i, const char* what) const;
    std::vector<Segment> segments_;
};

}  // namespace come::viewer
