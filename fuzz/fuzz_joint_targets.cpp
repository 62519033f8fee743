// Joint targets JSON for a 196-frame clip: anything parses to in-range targets or a clear
// std::runtime_error (pose clips name files that do not exist here: their errors too).
#include "come/skeleton/humanml3d.hpp"
#include "come/skeleton/joint_targets.hpp"
#include "fuzz_support.hpp"

#include <cmath>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace come;
    fuzz::expectOnlyRuntimeErrors([&] {
        const auto targets =
            parseJointTargets(fuzz::bytes(data, size), 196, "fuzz.json", "/nonexistent-fuzz-dir");
        if (targets.empty() || targets.size() > kMaxJointTargets)
            fuzz::broken("parsed targets outside 1..kMaxJointTargets");
        for (const JointTarget& t : targets) {
            if (t.frame < 0 || t.frame >= 196 || t.joint < 0 || t.joint >= kNumJoints)
                fuzz::broken("a parsed target is outside the clip or the skeleton");
            if (!(t.weight > 0.0f && t.weight <= kMaxTargetWeight))
                fuzz::broken("a parsed target's weight is out of range");
            for (int k = 0; k < 3; ++k)
                if (!std::isfinite(t.position[k])) fuzz::broken("a parsed position is not finite");
        }
    });
    return 0;
}
