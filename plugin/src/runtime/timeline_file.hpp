#pragma once
// Timeline files: the prompts of a composed clip over time, read by `come generate --timeline`
// and written by the viewer's timeline track.
//
//   {"segments": [{"prompt": "A person walks forward.", "start": 0, "end": 6},
//                 {"prompt": "A person waves the right hand.", "start": 6, "end": 9, "cfg": 3}]}
//
// Times in seconds (20 fps, rounded to frames); each segment starts where the previous one ends
// (the first at 0), lasts at least 1 s, and the last ends the clip (at most 60 s). "cfg" is
// optional (the request's scale otherwise). Gaps, overlaps, unknown fields, duplicate keys, wrong
// types, deeper nesting and files over kMaxTimelineBytes are errors naming the field.
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "runtime/composition_request.hpp"

namespace come {

inline constexpr size_t kMaxTimelineBytes = size_t(1) << 20;

struct Timeline {
    int frames = 0;
    std::vector<TimelineSegment> segments;
};

// Errors are std::runtime_error "NAME: field PATH: what" (e.g. "shot.json: field
// segments[1].start: 5 s leaves a gap after the previous segment's end at 4 s").
Timeline parseTimeline(std::string_view json, const std::string& nameForErrors,
                       const GeneratorLimits& limits = {});
Timeline readTimeline(const std::filesystem::path& path, const GeneratorLimits& limits = {});
// The file text for a timeline (parsing it back gives the same segments).
std::string formatTimeline(const Timeline& timeline);
// A composition request of the timeline's segments and nothing kept.
CompositionRequest timelineRequest(const Timeline& timeline);

}  // namespace come
