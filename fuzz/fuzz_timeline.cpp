// Timeline files (come generate --timeline, the viewer's sequence track): whatever parses is a
// valid composition request and writes and reads back to the same segments.
#include "fuzz_support.hpp"
#include "runtime/timeline_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace come;
    fuzz::expectOnlyRuntimeErrors([&] {
        const Timeline t = parseTimeline(fuzz::bytes(data, size), "fuzz.json");
        try {
            validateComposition(timelineRequest(t));
        } catch (const std::invalid_argument& e) {
            fuzz::broken(
                (std::string("a parsed timeline is not a valid composition: ") + e.what()).c_str());
        }
        const Timeline back = parseTimeline(formatTimeline(t), "written.json");
        if (back.frames != t.frames || back.segments.size() != t.segments.size())
            fuzz::broken("timeline write-read round trip changed its length");
        for (size_t i = 0; i < t.segments.size(); ++i) {
            const TimelineSegment &a = t.segments[i], &b = back.segments[i];
            if (a.prompt != b.prompt || a.startFrame != b.startFrame || a.endFrame != b.endFrame ||
                a.cfgScale != b.cfgScale)
                fuzz::broken(("timeline write-read round trip changed segment " + std::to_string(i))
                                 .c_str());
        }
    });
    return 0;
}
