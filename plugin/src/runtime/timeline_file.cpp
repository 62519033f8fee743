#include "runtime/timeline_file.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>

#include "come/skeleton/json_fields.hpp"
#include "runtime/request_validation.hpp"

namespace come {

namespace {

using json_fields::checkKeys;
using json_fields::fail;
using json_fields::finiteNumber;
using json_fields::secondsText;
using nlohmann::json;

constexpr int kMaxDepth = 3;  // root, the segments array, one segment

}  // namespace

Timeline parseTimeline(std::string_view text, const std::string& name,
                       const GeneratorLimits& limits) {
    if (text.size() > kMaxTimelineBytes)
        fail(name, "", "larger than " + std::to_string(kMaxTimelineBytes) + " bytes");
    const json root = json_fields::parseStrict(text, name, kMaxDepth);
    if (!root.is_object()) fail(name, "", "a timeline must be a JSON object");
    checkKeys(root, {"segments"}, name, "");
    if (!root.contains("segments")) fail(name, "segments", "missing");
    const json& segments = root["segments"];
    if (!segments.is_array() || segments.empty())
        fail(name, "segments", "must be a non-empty array of {prompt, start, end[, cfg]}");
    if (segments.size() > static_cast<size_t>(kMaxSegments))
        fail(name, "segments", "more than " + std::to_string(kMaxSegments) + " segments");
    Timeline timeline;
    double previousEnd = 0.0;
    for (size_t i = 0; i < segments.size(); ++i) {
        const std::string at = "segments[" + std::to_string(i) + "]";
        const json& s = segments[i];
        if (!s.is_object()) fail(name, at, "must be an object {prompt, start, end[, cfg]}");
        checkKeys(s, {"prompt", "start", "end", "cfg"}, name, at + ".");
        for (const char* required : {"prompt", "start", "end"})
            if (!s.contains(required)) fail(name, at + "." + required, "missing");
        if (!s["prompt"].is_string()) fail(name, at + ".prompt", "must be a string");
        TimelineSegment segment;
        segment.prompt = s["prompt"].get<std::string>();
        if (segment.prompt.size() > limits.maxPromptBytes)
            fail(name, at + ".prompt",
                 "longer than " + std::to_string(limits.maxPromptBytes) + " bytes");
        const double start = finiteNumber(s["start"], name, at + ".start");
        const double end = finiteNumber(s["end"], name, at + ".end");
        const int startFrame = static_cast<int>(std::lround(std::clamp(start, -1e6, 1e6) * kFps));
        const int endFrame = static_cast<int>(std::lround(std::clamp(end, -1e6, 1e6) * kFps));
        const int expected = i == 0 ? 0 : timeline.segments.back().endFrame;
        if (startFrame > expected)
            fail(name, at + ".start",
                 secondsText(start) + (i == 0
                                           ? " leaves a gap at the clip's start (must be 0)"
                                           : " leaves a gap after the previous segment's end at " +
                                                 secondsText(previousEnd)));
        if (startFrame < expected)
            fail(name, at + ".start",
                 secondsText(start) + (i == 0 ? " is before the clip's start (must be 0)"
                                              : " overlaps the previous segment, which ends at " +
                                                    secondsText(previousEnd)));
        if (endFrame - startFrame < kMinSegmentFrames)
            fail(name, at + ".end",
                 "the segment lasts " + secondsText(end - start) + "; at least 1 s is needed");
        if (endFrame > kMaxCompositionFrames)
            fail(name, at + ".end",
                 secondsText(end) + " is past the longest clip (" +
                     secondsText(double(kMaxCompositionFrames) / kFps) + ")");
        if (s.contains("cfg")) {
            const double cfg = finiteNumber(s["cfg"], name, at + ".cfg");
            if (cfg < 0.0 || cfg > kMaxCfgScale)
                fail(name, at + ".cfg",
                     "must be in [0, " + std::to_string(static_cast<int>(kMaxCfgScale)) + "]");
            segment.cfgScale = static_cast<float>(cfg);
        }
        segment.startFrame = startFrame;
        segment.endFrame = endFrame;
        previousEnd = end;
        timeline.segments.push_back(std::move(segment));
    }
    timeline.frames = timeline.segments.back().endFrame;
    return timeline;
}

Timeline readTimeline(const std::filesystem::path& path, const GeneratorLimits& limits) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error(path.string() + ": cannot open the timeline file");
    std::string text(kMaxTimelineBytes + 1, '\0');
    in.read(text.data(), static_cast<std::streamsize>(text.size()));
    text.resize(static_cast<size_t>(in.gcount()));
    return parseTimeline(text, path.string(), limits);
}

std::string formatTimeline(const Timeline& timeline) {
    json segments = json::array();
    for (const TimelineSegment& s : timeline.segments) {
        json segment = {{"prompt", s.prompt},
                        {"start", static_cast<double>(s.startFrame) / kFps},
                        {"end", static_cast<double>(s.endFrame) / kFps}};
        if (s.cfgScale) segment["cfg"] = *s.cfgScale;
        segments.push_back(std::move(segment));
    }
    return json{{"segments", segments}}.dump(2) + "\n";
}

CompositionRequest timelineRequest(const Timeline& timeline) {
    CompositionRequest r;
    r.frames = timeline.frames;
    r.segments = timeline.segments;
    return r;
}

}  // namespace come
