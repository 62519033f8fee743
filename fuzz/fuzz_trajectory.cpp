// Trajectory JSON for a 196-frame clip: whatever parses must write and read back identically.
#include "come/skeleton/trajectory.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace come;
    fuzz::expectOnlyRuntimeErrors([&] {
        const auto t = parseTrajectory(fuzz::bytes(data, size), 196, "fuzz.json");
        for (auto layout : {TrajectoryLayout::kKeyframes, TrajectoryLayout::kFrames}) {
            const auto back = parseTrajectory(formatTrajectory(t, layout), 196, "written.json");
            if (back.mask != t.mask || back.xyz != t.xyz)
                fuzz::broken("trajectory write-read round trip changed the constraint");
        }
    });
    return 0;
}
