#pragma once
// The HumanML3D motion representation: the 22-joint SMPL kinematic tree and the 263 feature
// columns, exactly as HumanML3D defines them (20 fps, metres, Y up).
#include <array>
#include <cstddef>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

namespace come {

inline constexpr int kNumJoints = 22;
inline constexpr int kFeatureDim = 263;
inline constexpr float kFps = 20.0f;
inline constexpr int kMinFrames = 40;   // HumanML3D's shortest clip
inline constexpr int kMaxFrames = 196;  // HumanML3D's training crop (9.8 s)

enum Joint : int {
    kPelvis = 0, kLeftHip, kRightHip, kSpine1, kLeftKnee, kRightKnee, kSpine2, kLeftAnkle,
    kRightAnkle, kSpine3, kLeftFoot, kRightFoot, kNeck, kLeftCollar, kRightCollar, kHead,
    kLeftShoulder, kRightShoulder, kLeftElbow, kRightElbow, kLeftWrist, kRightWrist
};

// Parent of each joint (-1 for the pelvis), from the kinematic chains below.
extern const std::array<int, kNumJoints> kJointParents;
// HumanML3D's kinematic chains: right leg, left leg, spine, right arm, left arm.
extern const std::array<std::vector<int>, 5> kKinematicChains;
// Raw offset directions HumanML3D's skeleton uses for IK.
extern const std::array<glm::vec3, kNumJoints> kRawOffsets;
// Joint i's left/right counterpart (itself on the centre line).
extern const std::array<int, kNumJoints> kMirrorJoint;
std::string_view jointName(int joint);

// Column layout of one 263-dim frame.
namespace columns {
inline constexpr int kRootAngularVelocity = 0;  // 1: about Y, radians per frame
inline constexpr int kRootLinearVelocity = 1;   // 2: XZ in the root frame, metres per frame
inline constexpr int kRootHeight = 3;           // 1
inline constexpr int kJointPositions = 4;       // 21 x 3: rotation-invariant positions (ric)
inline constexpr int kJointRotations = 67;      // 21 x 6: continuous 6D rotations
inline constexpr int kJointVelocities = 193;    // 22 x 3: local velocities
inline constexpr int kFootContacts = 259;       // 4: left ankle, left foot, right ankle, right foot
// The 7 groups whose standard deviations HumanML3D averages: {start, count}.
inline constexpr std::array<std::array<int, 2>, 7> kGroups = {{
    {0, 1}, {1, 2}, {3, 1}, {4, 63}, {67, 126}, {193, 66}, {259, 4}}};
}  // namespace columns

// A clip of 263-dim features, row-major (frames x 263).
struct FeatureClip {
    int frames = 0;
    std::vector<float> values;

    FeatureClip() = default;
    explicit FeatureClip(int n) : frames(n), values(static_cast<size_t>(n) * kFeatureDim, 0.0f) {}
    float* frame(int f) { return values.data() + static_cast<size_t>(f) * kFeatureDim; }
    const float* frame(int f) const { return values.data() + static_cast<size_t>(f) * kFeatureDim; }
};

// Global joint positions (frames x 22), metres, Y up.
struct JointClip {
    int frames = 0;
    std::vector<glm::vec3> positions;

    JointClip() = default;
    explicit JointClip(int n) : frames(n), positions(static_cast<size_t>(n) * kNumJoints) {}
    glm::vec3& at(int f, int j) { return positions[static_cast<size_t>(f) * kNumJoints + j]; }
    const glm::vec3& at(int f, int j) const {
        return positions[static_cast<size_t>(f) * kNumJoints + j];
    }
};

using SkeletonOffsets = std::array<glm::vec3, kNumJoints>;  // joint offsets from parents, metres

}  // namespace come
