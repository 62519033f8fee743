// BVH text: parse, then the checks and kinematics a loaded clip goes through; a clip that passes
// validateBvh must survive the write-read round trip.
#include "come/skeleton/bvh.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace come;
    // Bounded well below the defaults so one input cannot take the fuzzer's memory.
    BvhLimits limits;
    limits.maxFrames = 1 << 16;
    limits.maxValues = 1 << 22;
    fuzz::expectOnlyRuntimeErrors([&] {
        const BvhClip clip = parseBvh(fuzz::bytes(data, size), "fuzz.bvh", limits);
        (void)bvhPortabilityIssues(clip);
        if (clip.frames > 0 || clip.channelCount() == 0) {
            (void)bvhGlobalPositions(clip, 0);
            (void)bvhEndSitePositions(clip, clip.frames > 0 ? clip.frames - 1 : 0);
        }
        validateBvh(clip, "fuzz.bvh");
        const BvhClip back = parseBvh(formatBvh(clip), "written.bvh", limits);
        if (back.joints.size() != clip.joints.size() || back.frames != clip.frames ||
            back.motion != clip.motion)
            fuzz::broken("BVH write-read round trip changed the clip");
    });
    return 0;
}
