#include "eval/foot_skating.hpp"

#include <cmath>

namespace come::eval {

SkateCount footSkating(const JointClip& clip) {
    SkateCount count;
    for (int f = 1; f < clip.frames; ++f) {
        bool skating = false;
        for (int joint : {kLeftFoot, kRightFoot}) {
            const glm::vec3 a = clip.at(f - 1, joint), b = clip.at(f, joint);
            if (a.y >= kSkateHeightMetres || b.y >= kSkateHeightMetres) continue;
            if (std::hypot(b.x - a.x, b.z - a.z) > kSkateSlideMetres) skating = true;
        }
        count.skating += skating ? 1 : 0;
        ++count.pairs;
    }
    return count;
}

}  // namespace come::eval
