#pragma once
// Foot skating ratio (GMD / OmniControl's thresholds): the fraction of frame pairs in which
// either toe joint slides more than 2.5 cm horizontally while it is within 5 cm of the floor in
// both frames. Reported beside the trajectory errors because moving a clip's root onto a path
// (model/root_path_fit) can make planted feet slide.
#include "come/skeleton/humanml3d.hpp"

namespace come::eval {

inline constexpr float kSkateHeightMetres = 0.05f;
inline constexpr float kSkateSlideMetres = 0.025f;  // per frame at 20 fps

struct SkateCount {
    int64_t skating = 0, pairs = 0;
    double ratio() const { return pairs ? double(skating) / double(pairs) : 0.0; }
};

// Counts one clip's frame pairs; add clips' counts for a set's ratio.
SkateCount footSkating(const JointClip& clip);

}  // namespace come::eval
