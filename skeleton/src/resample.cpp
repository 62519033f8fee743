#include "come/skeleton/resample.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace come {

int resampledFrameCount(int frames, float fromFps, float toFps) {
    if (frames < 1) throw std::runtime_error("resample: the animation has no frames");
    if (!(fromFps > 0.0f && fromFps <= 1000.0f && toFps > 0.0f && toFps <= 1000.0f))
        throw std::runtime_error("resample: fps must be in (0, 1000]");
    const double duration = (frames - 1) / static_cast<double>(fromFps);
    const double count = std::floor(duration * toFps + 1e-6) + 1.0;
    if (count > 10'000'000) throw std::runtime_error("resample: too many frames");
    return static_cast<int>(count);
}

Animation resampleAnimation(const Animation& in, float fps) {
    const int frames = resampledFrameCount(in.frames, in.fps, fps);
    Animation out;
    out.fps = fps;
    out.frames = frames;
    out.bones = in.bones;
    out.rotations.resize(static_cast<size_t>(frames) * in.bones);
    out.translations.resize(out.rotations.size());
    if (!in.rootTrack.empty()) out.rootTrack.resize(frames);
    for (int i = 0; i < frames; ++i) {
        const double u = i * static_cast<double>(in.fps) / fps;  // source frame position
        int f0 = static_cast<int>(std::floor(u));
        if (f0 >= in.frames - 1) f0 = std::max(0, in.frames - 2);
        const int f1 = std::min(f0 + 1, in.frames - 1);
        const float a = static_cast<float>(std::clamp(u - f0, 0.0, 1.0));
        for (int b = 0; b < in.bones; ++b) {
            glm::quat q0 = in.rotation(f0, b), q1 = in.rotation(f1, b);
            if (glm::dot(q0, q1) < 0.0f) q1 = -q1;
            out.rotation(i, b) = glm::normalize(glm::slerp(q0, q1, a));
            out.translation(i, b) = glm::mix(in.translation(f0, b), in.translation(f1, b), a);
        }
        if (!in.rootTrack.empty())
            out.rootTrack[i] = glm::mix(in.rootTrack[f0], in.rootTrack[f1], a);
    }
    makeRotationsContinuous(out);
    return out;
}

}  // namespace come
