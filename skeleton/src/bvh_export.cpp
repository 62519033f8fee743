#include "come/skeleton/bvh_export.hpp"

#include <cctype>
#include <cmath>
#include <functional>
#include <stdexcept>

namespace come {
namespace {

bool uniform(const glm::vec3& s) {
    return std::fabs(s.x - s.y) <= 1e-5f * std::fabs(s.x) &&
           std::fabs(s.x - s.z) <= 1e-5f * std::fabs(s.x) && s.x > 0.0f;
}

// Picks the Euler triple equivalent to `e` (or its twin a+180, 180-b, c+180) that is closest
// to `previous`, unwrapping by whole turns, so that curves do not jump by 360 degrees.
glm::vec3 continuousEuler(glm::vec3 e, const glm::vec3& previous) {
    auto unwrap = [](glm::vec3 v, const glm::vec3& ref) {
        for (int k = 0; k < 3; ++k) v[k] += 360.0f * std::round((ref[k] - v[k]) / 360.0f);
        return v;
    };
    const glm::vec3 a = unwrap(e, previous);
    const glm::vec3 b = unwrap(glm::vec3(e.x + 180.0f, 180.0f - e.y, e.z + 180.0f), previous);
    return glm::length(a - previous) <= glm::length(b - previous) ? a : b;
}

}  // namespace

BvhClip animationToBvh(const Skeleton& skeleton, const Animation& anim) {
    validateAnimation(skeleton, anim, "BVH export");
    const int nb = static_cast<int>(skeleton.bones.size());
    int roots = 0;
    for (const Bone& b : skeleton.bones) roots += b.parent < 0;
    // Depth-first order (BVH nests children inside their parent's block).
    std::vector<std::vector<int>> children(nb);
    for (int b = 0; b < nb; ++b)
        if (skeleton.bones[b].parent >= 0) children[skeleton.bones[b].parent].push_back(b);
    std::vector<int> order, newIndex(nb, -1);
    std::function<void(int)> visit = [&](int b) {
        newIndex[b] = static_cast<int>(order.size());
        order.push_back(b);
        for (int c : children[b]) visit(c);
    };
    for (int b = 0; b < nb; ++b)
        if (skeleton.bones[b].parent < 0) visit(b);
    (void)roots;
    // BVH has no scale: uniform scales are folded into the children's offsets.
    std::vector<float> scaleAbove(nb, 1.0f);  // product of ancestors' scales
    for (int b = 0; b < nb; ++b) {
        const Bone& bone = skeleton.bones[b];
        if (!uniform(bone.scale))
            throw std::runtime_error("BVH export: bone '" + bone.name +
                                     "' has a non-uniform scale, which BVH cannot carry");
        scaleAbove[b] =
            bone.parent >= 0 ? scaleAbove[bone.parent] * skeleton.bones[bone.parent].scale.x : 1.0f;
    }
    std::vector<bool> moves(nb, false);
    for (int b = 0; b < nb; ++b) {
        if (skeleton.bones[b].parent < 0) moves[b] = true;
        for (int f = 1; f < anim.frames && !moves[b]; ++f)
            if (glm::length(anim.translation(f, b) - anim.translation(0, b)) >
                1e-7f * (1.0f + glm::length(anim.translation(0, b))))
                moves[b] = true;
    }
    const BvhChannel rotOrder[3] = {BvhChannel::Zrotation, BvhChannel::Xrotation,
                                    BvhChannel::Yrotation};
    BvhClip clip;
    for (int b : order) {
        const Bone& bone = skeleton.bones[b];
        BvhJoint j;
        j.name = bone.name;
        for (char& c : j.name)
            if (std::isspace(static_cast<unsigned char>(c)) || c == '{' || c == '}') c = '_';
        j.parent = bone.parent >= 0 ? newIndex[bone.parent] : -1;
        j.offset = anim.translation(0, b) * scaleAbove[b];
        if (moves[b])
            j.channels = {BvhChannel::Xposition, BvhChannel::Yposition, BvhChannel::Zposition};
        j.channels.insert(j.channels.end(), rotOrder, rotOrder + 3);
        j.hasEndSite = children[b].empty();
        clip.joints.push_back(j);
    }
    clip.frames = anim.frames;
    clip.frameTime = 1.0 / anim.fps;
    const int channels = clip.channelCount();
    clip.motion.resize(static_cast<size_t>(channels) * anim.frames);
    std::vector<glm::vec3> previous(nb, glm::vec3(0.0f));
    for (int f = 0; f < anim.frames; ++f) {
        float* row = clip.frame(f);
        int at = 0;
        for (int b : order) {
            if (moves[b]) {
                const glm::vec3 t = anim.translation(f, b) * scaleAbove[b];
                row[at++] = t.x;
                row[at++] = t.y;
                row[at++] = t.z;
            }
            glm::vec3 e = bvhEulerFromQuat(glm::normalize(anim.rotation(f, b)), rotOrder);
            if (f > 0) e = continuousEuler(e, previous[b]);
            previous[b] = e;
            row[at++] = e.x;
            row[at++] = e.y;
            row[at++] = e.z;
        }
    }
    return clip;
}

void writeAnimationBvh(const std::filesystem::path& path, const Skeleton& skeleton,
                       const Animation& animation) {
    writeBvh(path, animationToBvh(skeleton, animation));
}

}  // namespace come
