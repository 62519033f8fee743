// Retargeting joint maps (JSON naming a character's bones), against the SMPL and Bandai skeletons.
#include "come/skeleton/joint_map.hpp"
#include "come/skeleton/mannequin.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace come;
    static const Skeleton skeletons[] = {smplSkeleton(), bandaiSkeleton()};
    for (const Skeleton& skeleton : skeletons)
        fuzz::expectOnlyRuntimeErrors([&] {
            const JointMap map = jointMapFromJson(fuzz::bytes(data, size), skeleton, "fuzz.json");
            for (int j = 0; j < kNumJoints; ++j)
                if (map.bone[size_t(j)] >= int(skeleton.bones.size()))
                    fuzz::broken("joint map names a bone outside the skeleton");
            for (int j = 0; j < kNumJoints; ++j) (void)mappedParentJoint(map, j);
        });
    return 0;
}
