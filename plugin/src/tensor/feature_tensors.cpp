#include "tensor/feature_tensors.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace come {

FeatureClip featureClipOf(const torch::Tensor& features, int64_t row, int frames) {
    if (features.dim() != 3 || features.size(2) != kFeatureDim || row < 0 ||
        row >= features.size(0) || frames < 0 || frames > features.size(1))
        throw std::invalid_argument("featureClipOf: row " + std::to_string(row) + ", " +
                                    std::to_string(frames) + " frames of a tensor of shape " +
                                    c10::str(features.sizes()));
    const torch::Tensor rows =
        features[row].narrow(0, 0, frames).to(torch::kCPU, torch::kFloat32).contiguous();
    FeatureClip clip(frames);
    std::copy(rows.data_ptr<float>(), rows.data_ptr<float>() + rows.numel(), clip.values.begin());
    return clip;
}

torch::Tensor featureTensorOf(const FeatureClip& clip) {
    return torch::from_blob(const_cast<float*>(clip.values.data()), {1, clip.frames, kFeatureDim},
                            torch::kFloat32)
        .clone();
}

}  // namespace come
