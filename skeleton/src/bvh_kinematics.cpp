// Forward kinematics of BVH clips and the Euler-angle conversions of the BVH convention
// (intrinsic rotations in channel order, degrees).
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <glm/gtc/matrix_access.hpp>
#include <glm/mat3x3.hpp>

#include "come/skeleton/bvh.hpp"

namespace come {

namespace {

const glm::vec3 kAxes[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};

// The frame's values, or nullptr for the rest pose of a clip without channels. Also checks what
// forward kinematics relies on, so that a hand-built clip cannot index out of bounds.
const float* frameValues(const BvhClip& clip, int frame) {
    const int channels = clip.channelCount();
    const auto expected =
        static_cast<unsigned long long>(std::max(clip.frames, 0)) * static_cast<unsigned>(channels);
    if (clip.motion.size() != expected)
        throw std::runtime_error("BVH clip: motion holds " + std::to_string(clip.motion.size()) +
                                 " values, expected " + std::to_string(expected));
    for (std::size_t j = 0; j < clip.joints.size(); ++j) {
        const int p = clip.joints[j].parent;
        if (p < -1 || p >= static_cast<int>(j))
            throw std::runtime_error("BVH clip: joint " + std::to_string(j) +
                                     " has a parent that is not an earlier joint");
    }
    if (channels == 0 && frame == 0) return nullptr;
    return clip.frame(frame);  // range-checked
}

}  // namespace

glm::quat bvhQuatFromEuler(const float angles[3], const BvhChannel order[3]) {
    glm::quat q(1, 0, 0, 0);
    for (int i = 0; i < 3; ++i)
        q = q * glm::angleAxis(glm::radians(angles[i]), kAxes[bvhChannelAxis(order[i])]);
    return q;
}

glm::vec3 bvhEulerFromQuat(const glm::quat& q, const BvhChannel order[3]) {
    const int i = bvhChannelAxis(order[0]);
    const int j = bvhChannelAxis(order[1]);
    const int k = bvhChannelAxis(order[2]);
    if (!isBvhRotation(order[0]) || !isBvhRotation(order[1]) || !isBvhRotation(order[2]) ||
        i == j || j == k || i == k)
        throw std::invalid_argument("bvhEulerFromQuat: order must be three distinct rotations");
    // R = Ri(a) Rj(b) Rk(c). With s = +1 for cyclic (i, j, k) and -1 otherwise:
    //   R[i][k] = s sin b, R[j][k] = -s sin a cos b, R[k][k] = cos a cos b,
    //   R[i][j] = -s cos b sin c, R[i][i] = cos b cos c.
    const glm::mat3 m = glm::mat3_cast(glm::normalize(q));
    auto r = [&](int row, int col) { return static_cast<double>(m[col][row]); };  // column-major
    const double s = (j == (i + 1) % 3) ? 1.0 : -1.0;
    const double sinB = std::clamp(s * r(i, k), -1.0, 1.0);
    double a, b = std::asin(sinB), c;
    const double cosB = std::sqrt(r(i, i) * r(i, i) + r(i, j) * r(i, j));
    if (cosB > 1e-6) {
        a = std::atan2(-s * r(j, k), r(k, k));
        c = std::atan2(-s * r(i, j), r(i, i));
    } else {
        // Gimbal lock: only a +- c is defined; put it all in a (R = Ri(a) Rj(b), column j).
        c = 0.0;
        a = std::atan2(s * r(k, j), r(j, j));
    }
    const double toDeg = 180.0 / 3.14159265358979323846;
    return glm::vec3(static_cast<float>(a * toDeg), static_cast<float>(b * toDeg),
                     static_cast<float>(c * toDeg));
}

std::vector<glm::quat> bvhLocalRotations(const BvhClip& clip, int frame) {
    const float* values = frameValues(clip, frame);
    std::vector<glm::quat> rotations(clip.joints.size(), glm::quat(1, 0, 0, 0));
    std::size_t v = 0;
    for (std::size_t j = 0; j < clip.joints.size(); ++j) {
        glm::quat q(1, 0, 0, 0);
        for (BvhChannel c : clip.joints[j].channels) {
            const float value = values[v++];
            if (isBvhRotation(c))
                q = q * glm::angleAxis(glm::radians(value), kAxes[bvhChannelAxis(c)]);
        }
        rotations[j] = glm::normalize(q);
    }
    return rotations;
}

std::vector<glm::vec3> bvhLocalTranslations(const BvhClip& clip, int frame) {
    const float* values = frameValues(clip, frame);
    std::vector<glm::vec3> translations(clip.joints.size());
    std::size_t v = 0;
    for (std::size_t j = 0; j < clip.joints.size(); ++j) {
        glm::vec3 t = clip.joints[j].offset;
        for (BvhChannel c : clip.joints[j].channels) {
            const float value = values[v++];
            if (isBvhPosition(c)) t[bvhChannelAxis(c)] = value;
        }
        translations[j] = t;
    }
    return translations;
}

void bvhGlobalTransforms(const BvhClip& clip, int frame, std::vector<glm::quat>& rotations,
                         std::vector<glm::vec3>& positions) {
    const auto localR = bvhLocalRotations(clip, frame);
    const auto localT = bvhLocalTranslations(clip, frame);
    rotations.assign(clip.joints.size(), glm::quat(1, 0, 0, 0));
    positions.assign(clip.joints.size(), glm::vec3(0.0f));
    for (std::size_t j = 0; j < clip.joints.size(); ++j) {
        const int p = clip.joints[j].parent;
        if (p < 0) {
            rotations[j] = localR[j];
            positions[j] = localT[j];
        } else {
            rotations[j] = rotations[p] * localR[j];
            positions[j] = positions[p] + rotations[p] * localT[j];
        }
    }
}

std::vector<glm::vec3> bvhGlobalPositions(const BvhClip& clip, int frame) {
    std::vector<glm::quat> rotations;
    std::vector<glm::vec3> positions;
    bvhGlobalTransforms(clip, frame, rotations, positions);
    return positions;
}

std::vector<glm::vec3> bvhEndSitePositions(const BvhClip& clip, int frame) {
    std::vector<glm::quat> rotations;
    std::vector<glm::vec3> positions;
    bvhGlobalTransforms(clip, frame, rotations, positions);
    for (std::size_t j = 0; j < clip.joints.size(); ++j)
        if (clip.joints[j].hasEndSite) positions[j] += rotations[j] * clip.joints[j].endSiteOffset;
    return positions;
}

}  // namespace come
