#pragma once
// A window of a feature clip's frames as a clip of its own.
#include "come/skeleton/humanml3d.hpp"

namespace come {

// Frames [start, start + length) of `clip` (std::out_of_range outside it).
FeatureClip clipWindow(const FeatureClip& clip, int start, int length);

}  // namespace come
