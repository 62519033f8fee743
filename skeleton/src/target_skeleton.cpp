// The target skeleton's offsets. The numbers are HumanML3D's target offsets (MIT License,
// (c) 2022 Chuan Guo, github.com/EricGuo5513/HumanML3D) as float32, metres; a data test checks
// them against humanml3d-reference/target_offsets.npy.
#include "come/skeleton/target_skeleton.hpp"

#include <cmath>

#include <glm/geometric.hpp>
#include <stdexcept>
#include <string>

namespace come {

float humanml3dTargetLegLength() {
    const auto& t = humanml3dTargetOffsets();
    return 0.5f * (glm::length(t[kLeftKnee]) + glm::length(t[kLeftAnkle]) +
                   glm::length(t[kRightKnee]) + glm::length(t[kRightAnkle]));
}

const SkeletonOffsets& humanml3dTargetOffsets() {
    static const SkeletonOffsets offsets = {{
        {0.0f, 0.0f, 0.0f},           // pelvis
        {0.103073947f, 0.0f, 0.0f},   // l_hip
        {-0.109883353f, 0.0f, 0.0f},  // r_hip
        {0.0f, 0.131568253f, 0.0f},   // spine1
        {0.0f, -0.393623173f, 0.0f},  // l_knee
        {0.0f, -0.390188128f, 0.0f},  // r_knee
        {0.0f, 0.14319025f, 0.0f},    // spine2
        {0.0f, -0.432433009f, 0.0f},  // l_ankle
        {0.0f, -0.425643355f, 0.0f},  // r_ankle
        {0.0f, 0.0573647022f, 0.0f},  // spine3
        {0.0f, 0.0f, 0.143381745f},   // l_foot
        {0.0f, 0.0f, 0.149418652f},   // r_foot
        {0.0f, 0.219359994f, 0.0f},   // neck
        {0.13748683f, 0.0f, 0.0f},    // l_collar
        {-0.143382832f, 0.0f, 0.0f},  // r_collar
        {0.0f, 0.0f, 0.103039272f},   // head
        {0.0f, -0.131613985f, 0.0f},  // l_shoulder
        {0.0f, -0.122984305f, 0.0f},  // r_shoulder
        {0.0f, -0.256839842f, 0.0f},  // l_elbow
        {0.0f, -0.263091862f, 0.0f},  // r_elbow
        {0.0f, -0.266011864f, 0.0f},  // l_wrist
        {0.0f, -0.269876301f, 0.0f},  // r_wrist
    }};
    return offsets;
}

SkeletonOffsets offsetsFromJoints(const JointClip& clip, int frame) {
    if (frame < 0 || frame >= clip.frames ||
        clip.positions.size() < static_cast<size_t>(clip.frames) * kNumJoints)
        throw std::runtime_error("offsetsFromJoints: frame " + std::to_string(frame) +
                                 " out of range");
    SkeletonOffsets out{};
    for (int j = 1; j < kNumJoints; ++j) {
        const glm::vec3 d = clip.at(frame, j) - clip.at(frame, kJointParents[j]);
        out[j] = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z) * kRawOffsets[j];
    }
    return out;
}

}  // namespace come
