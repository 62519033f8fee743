// Timeline files and composition requests: what `come generate --timeline` and the builders of
// continuation, in-betweening and span requests accept, and every refusal naming its field.
#include <gtest/gtest.h>

#include "runtime/composition_request.hpp"
#include "runtime/timeline_file.hpp"
#include "support/expect_error.hpp"

using namespace come;
using come::test::expectThrowNaming;

namespace {

Timeline parse(const std::string& json) {
    return parseTimeline(json, "shot.json");
}

FeatureClip rampClip(int frames) {
    FeatureClip clip(frames);
    for (size_t i = 0; i < clip.values.size(); ++i) clip.values[i] = 0.001f * float(i % 997);
    return clip;
}

}  // namespace

TEST(TimelineFile, ReadsSegmentsInFrames) {
    const Timeline t = parse(R"({"segments": [
        {"prompt": "A person walks forward.", "start": 0, "end": 6},
        {"prompt": "A person waves the right hand.", "start": 6, "end": 9.5, "cfg": 3}]})");
    ASSERT_EQ(t.segments.size(), 2u);
    EXPECT_EQ(t.frames, 190);
    EXPECT_EQ(t.segments[0].endFrame, 120);
    EXPECT_EQ(t.segments[1].startFrame, 120);
    EXPECT_FALSE(t.segments[0].cfgScale.has_value());
    EXPECT_EQ(t.segments[1].cfgScale.value(), 3.0f);
    const Timeline back = parse(formatTimeline(t));
    ASSERT_EQ(back.segments.size(), 2u);
    for (size_t i = 0; i < 2; ++i) {
        EXPECT_EQ(back.segments[i].prompt, t.segments[i].prompt);
        EXPECT_EQ(back.segments[i].startFrame, t.segments[i].startFrame);
        EXPECT_EQ(back.segments[i].endFrame, t.segments[i].endFrame);
        EXPECT_EQ(back.segments[i].cfgScale, t.segments[i].cfgScale);
    }
    EXPECT_NO_THROW(validateComposition(timelineRequest(t)));
}

TEST(TimelineFile, RefusalsNameTheField) {
    const auto refused = [](const std::string& json, const std::string& needle) {
        expectThrowNaming([&] { parse(json); }, needle);
    };
    refused(R"({"segments": [{"prompt": "a", "start": 0, "end": 4},
                             {"prompt": "b", "start": 5, "end": 8}]})",
            "segments[1].start: 5 s leaves a gap after the previous segment's end at 4 s");
    refused(R"({"segments": [{"prompt": "a", "start": 0, "end": 4},
                             {"prompt": "b", "start": 3, "end": 8}]})",
            "segments[1].start: 3 s overlaps the previous segment");
    refused(R"({"segments": [{"prompt": "a", "start": 1, "end": 4}]})",
            "segments[0].start: 1 s leaves a gap at the clip's start");
    refused(R"({"segments": [{"prompt": "a", "start": 0, "end": 0.5}]})",
            "segments[0].end: the segment lasts 0.5 s");
    refused(R"({"segments": [{"prompt": "a", "start": 0, "end": 61}]})",
            "segments[0].end: 61 s is past the longest clip");
    refused(R"({"segments": [{"prompt": "a", "start": 0, "end": 4, "speed": 2}]})",
            "segments[0].speed");
    refused(R"({"segments": [{"prompt": "a", "start": 0}]})", "segments[0].end: missing");
    refused(R"({"segments": [{"prompt": 3, "start": 0, "end": 4}]})",
            "segments[0].prompt: must be a string");
    refused(R"({"segments": [{"prompt": "a", "start": "0", "end": 4}]})",
            "segments[0].start: must be a number");
    refused(R"({"segments": [{"prompt": "a", "start": 0, "end": 4, "cfg": 50}]})",
            "segments[0].cfg: must be in [0, 20]");
    refused(R"({"segments": [{"prompt": "a", "start": 0, "end": 1e400}]})", "number overflow");
    refused(R"({"segments": []})", "segments");
    refused(R"({"segs": []})", "segs");
    refused(R"({"segments": [{"prompt": "a", "prompt": "b", "start": 0, "end": 4}]})", "prompt");
    refused(R"({"segments": [{"prompt": "a", "start": 0, "end": [[4]]}]})", "shot.json");
    refused("{\"segments\": [{\"prompt\": \"\xff\", \"start\": 0, \"end\": 4}]}",
            "ill-formed UTF-8");
    refused("[1, 2", "shot.json");
    refused(std::string(kMaxTimelineBytes + 1, ' '), "larger than");
}

TEST(CompositionRequest, BuildersKeepTheGivenFrames) {
    const FeatureClip a = rampClip(50), b = rampClip(30);
    const CompositionRequest extend = continuationRequest(a, "walk", 3.0f);
    EXPECT_EQ(extend.frames, 110);
    EXPECT_EQ(extend.keep[49], 1);
    EXPECT_EQ(extend.keep[50], 0);
    EXPECT_EQ(extend.kept.frame(49)[5], a.frame(49)[5]);
    EXPECT_NO_THROW(validateComposition(extend));

    const CompositionRequest between = inbetweenRequest(a, b, "turn", 2.0f);
    EXPECT_EQ(between.frames, 120);
    EXPECT_EQ(between.keep[89], 0);
    EXPECT_EQ(between.keep[90], 1);
    EXPECT_EQ(between.kept.frame(90)[7], b.frame(0)[7]);

    const CompositionRequest span = spanRequest(a, 10, 30, "jump");
    EXPECT_EQ(span.frames, 50);
    EXPECT_EQ(span.keep[9], 1);
    EXPECT_EQ(span.keep[10], 0);
    EXPECT_EQ(span.keep[29], 0);
    EXPECT_EQ(span.keep[30], 1);
}

TEST(CompositionRequest, RefusesWhatCannotBeComposed) {
    const FeatureClip a = rampClip(50);
    expectThrowNaming<std::invalid_argument>([&] { spanRequest(a, 40, 60, "x"); },
                                             "span: frames [40, 60)");
    expectThrowNaming<std::invalid_argument>([&] { continuationRequest(a, "x", -1.0f); },
                                             "continuation: seconds");
    expectThrowNaming<std::invalid_argument>([&] { continuationRequest(FeatureClip(), "x", 2.0f); },
                                             "continuation: the clip");
    expectThrowNaming<std::invalid_argument>(
        [&] { validateComposition(continuationRequest(a, "x", 59.0f)); },
        "the clip must last 1 to 60 s (20..1200 frames); got 1230 frames, 61.50 s");
    CompositionRequest r = continuationRequest(a, "x", 2.0f);
    r.kept.frame(3)[4] = std::nanf("");
    expectThrowNaming<std::invalid_argument>([&] { validateComposition(r); },
                                             "kept frame 3 has a non-finite feature 4");
    r = spanRequest(a, 10, 30, "x");
    std::fill(r.keep.begin(), r.keep.end(), 1);
    expectThrowNaming<std::invalid_argument>([&] { validateComposition(r); }, "nothing to make");
    r = continuationRequest(a, "x", 2.0f);
    r.segments.push_back({"y", r.frames, r.frames + 20, std::nullopt});
    expectThrowNaming<std::invalid_argument>([&] { validateComposition(r); },
                                             "the segments end at frame 110, the clip at 90");
    r = continuationRequest(a, "x", 2.0f);
    r.trajectory = PelvisTrajectory{{glm::vec3(0.0f)}, {kTrajectoryExact}};
    expectThrowNaming<std::invalid_argument>([&] { validateComposition(r); },
                                             "trajectory: applies to a timeline");
    Timeline t;
    t.frames = 40;
    t.segments = {{"walk", 0, 40, std::nullopt}};
    r = timelineRequest(t);
    r.trajectory = PelvisTrajectory{std::vector<glm::vec3>(41), std::vector<uint8_t>(41, 1)};
    expectThrowNaming<std::invalid_argument>([&] { validateComposition(r); }, "needs 1..40");
    r.trajectory = PelvisTrajectory{{glm::vec3(std::nanf(""), 0.0f, 0.0f)}, {1}};
    expectThrowNaming<std::invalid_argument>([&] { validateComposition(r); },
                                             "frame 0 is constrained but not finite");
    r = continuationRequest(a, "x", 2.0f);
    r.segments[0].cfgScale = 25.0f;
    expectThrowNaming<std::invalid_argument>([&] { validateComposition(r); },
                                             "segment 0: cfg scale");
}
