#pragma once
// Frame-rate conversion of an animation (HumanML3D's 20 fps to 30 or 60 for engines and BVH):
// rotations by spherical interpolation, translations and the root track linearly.
#include "come/skeleton/animation.hpp"

namespace come {

// Frames at t = i / fps for t within the source's duration (frames - 1) / source fps, so the
// result never extrapolates: 170 frames at 20 fps become 254 at 30 fps, 508 at 60 fps.
int resampledFrameCount(int frames, float fromFps, float toFps);
// Throws std::runtime_error for fps outside (0, 1000] or an empty animation.
Animation resampleAnimation(const Animation& animation, float fps);

}  // namespace come
