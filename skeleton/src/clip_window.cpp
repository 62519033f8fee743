#include "come/skeleton/clip_window.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace come {

FeatureClip clipWindow(const FeatureClip& clip, int start, int length) {
    if (start < 0 || length < 0 || start > clip.frames - length)
        throw std::out_of_range("clipWindow: frames " + std::to_string(start) + " to " +
                                std::to_string(start + length) + " of a clip of " +
                                std::to_string(clip.frames));
    FeatureClip out(length);
    std::copy(clip.frame(start), clip.frame(start) + static_cast<size_t>(length) * kFeatureDim,
              out.values.begin());
    return out;
}

}  // namespace come
