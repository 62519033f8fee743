// Rig maps: parse, then bind against the Bandai rig's joint names and map one frame.
#include <glm/vec3.hpp>

#include "come/skeleton/rig_map.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace come;
    static const std::vector<std::string> names = {
        "joint_Root", "Hips",       "Spine",      "Chest",      "Neck",       "Head",
        "Shoulder_L", "UpperArm_L", "LowerArm_L", "Hand_L",     "Shoulder_R", "UpperArm_R",
        "LowerArm_R", "Hand_R",     "UpperLeg_L", "LowerLeg_L", "Foot_L",     "Toes_L",
        "UpperLeg_R", "LowerLeg_R", "Foot_R",     "Toes_R"};
    fuzz::expectOnlyRuntimeErrors([&] {
        const RigMap map = parseRigMap(fuzz::bytes(data, size), "fuzz.json");
        const BoundRigMap bound = bindRigMap(map, names, "fuzz.bvh");
        std::vector<glm::vec3> positions(names.size(), glm::vec3(1.0f, 2.0f, 3.0f));
        glm::vec3 out[kNumJoints];
        applyRigMap(bound, positions, out);
    });
    return 0;
}
