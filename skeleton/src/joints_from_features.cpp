// HumanML3D's recover_root_rot_pos / recover_from_ric / recover_from_rot: 263-dim features ->
// global joint positions. float32 arithmetic with float64 running sums (torch's cumsum on CPU).
#include <cmath>
#include <stdexcept>
#include <string>

#include "come/skeleton/features.hpp"
#include "come/skeleton/quaternion.hpp"

namespace come {
namespace {

using Vec3f = Vec3<float>;
using Quatf = Quat<float>;

void validate(const FeatureClip& f, const char* what) {
    if (f.frames < 1) throw std::runtime_error(std::string(what) + ": the clip has no frames");
    if (f.values.size() != static_cast<size_t>(f.frames) * kFeatureDim)
        throw std::runtime_error(std::string(what) + ": feature clip size does not match frames");
    for (size_t i = 0; i < f.values.size(); ++i)
        if (!std::isfinite(f.values[i]))
            throw std::runtime_error(std::string(what) + ": non-finite feature at frame " +
                                     std::to_string(i / kFeatureDim) + ", column " +
                                     std::to_string(i % kFeatureDim));
}

void recoverRootUnchecked(const FeatureClip& f, std::vector<glm::quat>& rotation,
                          std::vector<glm::vec3>& position) {
    rotation.assign(f.frames, qIdentity<float>());
    position.assign(f.frames, glm::vec3(0.0f));
    double angle = 0.0;  // yaw half-angle, integrated from the previous frames' velocities
    double x = 0.0, z = 0.0;
    for (int t = 0; t < f.frames; ++t) {
        if (t > 0) angle += f.frame(t - 1)[columns::kRootAngularVelocity];
        const float a = static_cast<float>(angle);
        rotation[t] = qYawHalfAngle(a);
        if (t > 0) {
            const float* prev = f.frame(t - 1);
            const Vec3f step =
                qrot(qinv(rotation[t]), Vec3f(prev[columns::kRootLinearVelocity], 0.0f,
                                              prev[columns::kRootLinearVelocity + 1]));
            x += step.x;
            z += step.z;
        }
        position[t] = glm::vec3(static_cast<float>(x), f.frame(t)[columns::kRootHeight],
                                static_cast<float>(z));
    }
}

}  // namespace

void recoverRoot(const FeatureClip& features, std::vector<glm::quat>& rootRotation,
                 std::vector<glm::vec3>& rootPosition) {
    validate(features, "recoverRoot");
    recoverRootUnchecked(features, rootRotation, rootPosition);
}

JointClip jointsFromFeatures(const FeatureClip& features) {
    validate(features, "jointsFromFeatures");
    std::vector<glm::quat> rotation;
    std::vector<glm::vec3> root;
    recoverRootUnchecked(features, rotation, root);
    JointClip out(features.frames);
    for (int t = 0; t < features.frames; ++t) {
        const float* row = features.frame(t);
        const Quatf toWorld = qinv(rotation[t]);
        out.at(t, 0) = root[t];
        for (int j = 1; j < kNumJoints; ++j) {
            const float* ric = row + columns::kJointPositions + 3 * (j - 1);
            Vec3f p = qrot(toWorld, Vec3f(ric[0], ric[1], ric[2]));
            p.x += root[t].x;
            p.z += root[t].z;
            out.at(t, j) = p;
        }
    }
    return out;
}

JointClip jointsFromRotations(const FeatureClip& features, const SkeletonOffsets& offsets) {
    validate(features, "jointsFromRotations");
    std::vector<glm::quat> rotation;
    std::vector<glm::vec3> root;
    recoverRootUnchecked(features, rotation, root);
    JointClip out(features.frames);
    for (int t = 0; t < features.frames; ++t) {
        const float* row = features.frame(t);
        float rootC6[6];
        quatToCont6d(rotation[t], rootC6);
        const glm::mat3 rootM = cont6dToMatrix(rootC6);
        out.at(t, 0) = root[t];
        for (const auto& chain : kKinematicChains) {
            glm::mat3 m = rootM;
            for (size_t i = 1; i < chain.size(); ++i) {
                const int j = chain[i];
                m = m * cont6dToMatrix(row + columns::kJointRotations + 6 * (j - 1));
                out.at(t, j) = matVec(m, Vec3f(offsets[j])) + out.at(t, chain[i - 1]);
            }
        }
    }
    return out;
}

std::vector<std::array<glm::quat, kNumJoints>> localRotationsFromFeatures(
    const FeatureClip& features) {
    validate(features, "localRotationsFromFeatures");
    std::vector<glm::quat> rotation;
    std::vector<glm::vec3> root;
    recoverRootUnchecked(features, rotation, root);
    std::vector<std::array<glm::quat, kNumJoints>> out(features.frames);
    for (int t = 0; t < features.frames; ++t) {
        out[t][0] = rotation[t];
        for (int j = 1; j < kNumJoints; ++j)
            out[t][j] = cont6dToQuat(features.frame(t) + columns::kJointRotations + 6 * (j - 1));
    }
    return out;
}

}  // namespace come
