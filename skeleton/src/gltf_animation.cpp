// Animations from glTF: the first animation's rotation and translation channels, sampled.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "come/skeleton/atomic_file.hpp"
#include "come/skeleton/character_gltf.hpp"
#include "gltf_model.hpp"

namespace come {
namespace {

using gltf::Context;
using gltf::View;
using gltf::viewAccessor;

void readAnimation(const Context& ctx, float fps, GltfAnimated& out) {
    const auto& model = ctx.model;
    if (model.animations.empty()) ctx.fail("animations", "the file has no animation");
    const tinygltf::Animation& anim = model.animations[0];
    const Skeleton& sk = out.character.skeleton;
    struct Track {
        int bone;
        bool rotation;
        bool step;
        View times, values;
    };
    std::vector<Track> tracks;
    float duration = 0.0f;
    const int64_t maxKeys = 10'000'000;
    for (size_t c = 0; c < anim.channels.size(); ++c) {
        const auto& ch = anim.channels[c];
        const std::string where = "animation 0 channel " + std::to_string(c);
        if (ch.target_node < 0 || ch.target_node >= static_cast<int>(model.nodes.size()))
            ctx.fail(where, "target node out of range");
        const int bone = sk.find(gltf::nodeName(model, ch.target_node));
        if (bone < 0) continue;
        if (ch.target_path != "rotation" && ch.target_path != "translation") continue;
        if (ch.sampler < 0 || ch.sampler >= static_cast<int>(anim.samplers.size()))
            ctx.fail(where, "sampler out of range");
        const auto& sampler = anim.samplers[ch.sampler];
        if (sampler.interpolation == "CUBICSPLINE") ctx.fail(where, "CUBICSPLINE is not supported");
        Track t;
        t.bone = bone;
        t.rotation = ch.target_path == "rotation";
        t.step = sampler.interpolation == "STEP";
        t.times = viewAccessor(ctx, sampler.input, where + " input", 1,
                               {TINYGLTF_COMPONENT_TYPE_FLOAT}, maxKeys);
        t.values = viewAccessor(ctx, sampler.output, where + " output", t.rotation ? 4 : 3,
                                {TINYGLTF_COMPONENT_TYPE_FLOAT}, maxKeys);
        if (t.values.count != t.times.count) ctx.fail(where, "input and output counts differ");
        for (int64_t k = 0; k < t.times.count; ++k) {
            const float time = t.times.get(k, 0);
            if (!std::isfinite(time) || time < 0.0f || (k > 0 && !(time > t.times.get(k - 1, 0))))
                ctx.fail(where, "key times must be finite, non-negative and increasing");
        }
        duration = std::max(duration, t.times.get(t.times.count - 1, 0));
        tracks.push_back(t);
    }
    if (duration > 3600.0f) ctx.fail("animation 0", "longer than an hour");
    const int frames = static_cast<int>(std::floor(duration * fps + 1e-3f)) + 1;
    const int64_t samples = int64_t{frames} * static_cast<int64_t>(sk.bones.size());
    if (samples > ctx.limits.maxAnimationSamples)
        ctx.fail("animation 0", std::to_string(frames) + " frames x " +
                                    std::to_string(sk.bones.size()) +
                                    " bones exceeds the limit of " +
                                    std::to_string(ctx.limits.maxAnimationSamples) + " samples");
    out.animation = restAnimation(sk, frames, fps);
    for (const Track& t : tracks)
        for (int f = 0; f < frames; ++f) {
            const float time = f / fps;
            int64_t lo = 0, hi = t.times.count;  // last key <= time
            while (hi - lo > 1) {
                const int64_t mid = (lo + hi) / 2;
                if (t.times.get(mid, 0) <= time)
                    lo = mid;
                else
                    hi = mid;
            }
            int64_t k1 = std::min(lo + 1, t.times.count - 1);
            float u = 0.0f;
            const float t0 = t.times.get(lo, 0), t1 = t.times.get(k1, 0);
            if (!t.step && k1 != lo && time > t0)
                u = std::clamp((time - t0) / (t1 - t0), 0.0f, 1.0f);
            if (time <= t0) k1 = lo;
            if (t.rotation) {
                auto q = [&](int64_t k) {
                    glm::quat r(t.values.get(k, 3), t.values.get(k, 0), t.values.get(k, 1),
                                t.values.get(k, 2));
                    const float n = std::sqrt(r.x * r.x + r.y * r.y + r.z * r.z + r.w * r.w);
                    if (!(n > 0.5f && n < 1.5f))
                        ctx.fail("animation 0", "a rotation key is not a unit quaternion");
                    return r / n;
                };
                out.animation.rotation(f, t.bone) = glm::normalize(glm::slerp(q(lo), q(k1), u));
            } else {
                auto v = [&](int64_t k) {
                    return glm::vec3(t.values.get(k, 0), t.values.get(k, 1), t.values.get(k, 2));
                };
                out.animation.translation(f, t.bone) = glm::mix(v(lo), v(k1), u);
            }
        }
    validateAnimation(sk, out.animation, ctx.file);
}

}  // namespace

GltfAnimated loadAnimatedGltf(const std::string& path, float fps, const CharacterLimits& limits) {
    if (!(fps > 0.0f && fps <= 1000.0f))
        throw std::runtime_error(path + ": fps must be in (0, 1000]");
    const std::string bytes = readFileLimited(path, limits.maxFileBytes);
    std::string base = std::filesystem::path(path).parent_path().string();
    if (base.empty()) base = ".";
    tinygltf::Model model;
    gltf::parseModel(bytes, path, base, limits, model);
    const Context ctx{model, path, limits};
    GltfAnimated out;
    out.character = gltf::flatten(ctx);
    readAnimation(ctx, fps, out);
    return out;
}

}  // namespace come
