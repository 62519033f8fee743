#pragma once
// A rig map: how a source skeleton's joints (a BVH rig) give HumanML3D's 22 SMPL joints.
// Each SMPL joint is one source joint, or a point between two source joints
// (position = (1 - t) * from + t * to), e.g. SMPL's three spine joints spread between the
// source's hips, spine and chest. The map also states the source's units and up axis, so that
// mapped positions come out in metres, Y up.
//
// JSON (every field checked; unknown fields are errors):
// {
//   "format": "come-rig-map", "version": 1,
//   "name": "bandai-namco",                  // free text, for messages
//   "units_to_metres": 0.01,                 // source unit -> metres, in (0, 1000]
//   "up_axis": "Y",                          // "Y" or "Z" (Z-up sources are turned to Y up)
//   "pelvis": "Hips",                        // the source joint that is SMPL's pelvis (root)
//   "joints": {                              // the other 21 SMPL joints, by HumanML3D's names
//     "l_hip": "UpperLeg_L",
//     "spine1": {"from": "Hips", "to": "Spine", "t": 0.6},
//     ...
//   }
// }
#include <array>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include "come/skeleton/humanml3d.hpp"

namespace come {

struct RigJointSource {
    std::string from;  // source joint name
    std::string to;    // empty: the joint is `from` itself
    float t = 0.0f;    // in [0, 1]
};

struct RigMap {
    std::string name;
    double unitsToMetres = 1.0;
    char upAxis = 'Y';
    std::array<RigJointSource, kNumJoints> joints;  // indexed by come::Joint; [0] is the pelvis
};

// Parses and validates; errors are std::runtime_error "NAME: field PATH: what" (e.g.
// "bandai.json: joints.spine1.t: must be in [0, 1]"). Bounded: at most 64 KiB of JSON.
RigMap parseRigMap(std::string_view json, const std::string& nameForErrors);
RigMap readRigMap(const std::filesystem::path& path);

// A rig map resolved against one source skeleton's joint names.
struct BoundRigMap {
    std::array<int, kNumJoints> from{}, to{};  // source indices; to == -1 for a single joint
    std::array<float, kNumJoints> t{};
    float scale = 1.0f;
    char upAxis = 'Y';
};

// Errors name `what` (the source file) and every SMPL joint whose source joint is missing.
BoundRigMap bindRigMap(const RigMap& map, const std::vector<std::string>& sourceJointNames,
                       const std::string& what);

// The 22 SMPL joint positions (metres, Y up) from one frame of source global positions.
void applyRigMap(const BoundRigMap& map, const std::vector<glm::vec3>& sourcePositions,
                 glm::vec3* out);

}  // namespace come
