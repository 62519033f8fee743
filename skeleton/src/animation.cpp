#include "come/skeleton/animation.hpp"

#include <cmath>
#include <stdexcept>

namespace come {

Animation restAnimation(const Skeleton& skeleton, int frames, float fps) {
    Animation a;
    a.fps = fps;
    a.frames = frames;
    a.bones = static_cast<int>(skeleton.bones.size());
    a.rotations.resize(static_cast<size_t>(frames) * a.bones);
    a.translations.resize(a.rotations.size());
    for (int f = 0; f < frames; ++f)
        for (int b = 0; b < a.bones; ++b) {
            a.rotation(f, b) = skeleton.bones[b].rotation;
            a.translation(f, b) = skeleton.bones[b].translation;
        }
    return a;
}

void validateAnimation(const Skeleton& skeleton, const Animation& a, const std::string& what) {
    auto fail = [&](const std::string& m) { throw std::runtime_error(what + ": " + m); };
    if (a.bones != static_cast<int>(skeleton.bones.size()))
        fail("animation has " + std::to_string(a.bones) + " bones, the skeleton " +
             std::to_string(skeleton.bones.size()));
    if (a.frames < 1) fail("animation has no frames");
    if (!(a.fps > 0.0f && a.fps <= 1000.0f)) fail("fps must be in (0, 1000]");
    const size_t n = static_cast<size_t>(a.frames) * static_cast<size_t>(a.bones);
    if (a.rotations.size() != n || a.translations.size() != n) fail("track sizes differ");
    if (!a.rootTrack.empty() && a.rootTrack.size() != static_cast<size_t>(a.frames))
        fail("root track size differs from the frame count");
    for (size_t i = 0; i < n; ++i) {
        const glm::quat& q = a.rotations[i];
        const glm::vec3& t = a.translations[i];
        const float len = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
        if (!(std::fabs(len - 1.0f) < 1e-3f))
            fail("frame " + std::to_string(i / a.bones) + " bone '" +
                 skeleton.bones[i % a.bones].name + "': rotation is not a unit quaternion");
        if (!std::isfinite(t.x) || !std::isfinite(t.y) || !std::isfinite(t.z))
            fail("frame " + std::to_string(i / a.bones) + " bone '" +
                 skeleton.bones[i % a.bones].name + "': translation is not finite");
    }
}

std::vector<glm::mat4> animationGlobals(const Skeleton& skeleton, const Animation& a, int frame) {
    std::vector<glm::mat4> g(skeleton.bones.size());
    for (size_t b = 0; b < skeleton.bones.size(); ++b) {
        const glm::mat4 local =
            composeTrs(a.translation(frame, static_cast<int>(b)),
                       a.rotation(frame, static_cast<int>(b)), skeleton.bones[b].scale);
        const int p = skeleton.bones[b].parent;
        g[b] = p >= 0 ? g[p] * local : local;
    }
    return g;
}

std::vector<glm::vec3> animationGlobalPositions(const Skeleton& skeleton, const Animation& a,
                                                int frame) {
    const auto g = animationGlobals(skeleton, a, frame);
    std::vector<glm::vec3> out(g.size());
    for (size_t b = 0; b < g.size(); ++b) out[b] = glm::vec3(g[b][3]);
    return out;
}

void makeRotationsContinuous(Animation& a) {
    for (int b = 0; b < a.bones; ++b)
        for (int f = 1; f < a.frames; ++f) {
            const glm::quat& prev = a.rotation(f - 1, b);
            glm::quat& q = a.rotation(f, b);
            if (glm::dot(prev, q) < 0.0f) q = -q;
        }
}

}  // namespace come
