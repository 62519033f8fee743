#pragma once
// Helpers shared by the model tests.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <string>

#include "come/skeleton/humanml3d.hpp"

namespace come::model::test {

// A feature clip as a (1, T, 263) tensor (a copy).
inline torch::Tensor featuresAsTensor(const FeatureClip& clip) {
    return torch::from_blob(const_cast<float*>(clip.values.data()), {1, clip.frames, kFeatureDim},
                            torch::kFloat)
        .clone();
}

// The first clip of a (B, T, 263) tensor as a feature clip (a copy).
inline FeatureClip clipFromTensor(const torch::Tensor& t) {
    const auto rows = t[0].contiguous();
    FeatureClip clip(static_cast<int>(rows.size(0)));
    std::copy(rows.data_ptr<float>(), rows.data_ptr<float>() + clip.values.size(),
              clip.values.begin());
    return clip;
}

// Gives every all-zero parameter (AdaLN-Zero, zero-init heads, ControlNet zero linears) small
// random values, so outputs and gradients are not trivially zero.
inline void perturbZeroParameters(torch::nn::Module& module, double stddev = 0.05) {
    torch::NoGradGuard noGrad;
    for (auto& p : module.parameters(true))
        if (p.abs().max().item<double>() == 0.0) p.add_(torch::randn_like(p) * stddev);
}

// Every parameter received a defined, finite, non-zero gradient.
inline void expectAllGradients(torch::nn::Module& module) {
    for (const auto& p : module.named_parameters(true)) {
        const torch::Tensor& g = p.value().grad();
        ASSERT_TRUE(g.defined()) << "no gradient reached " << p.key();
        const double norm = g.norm().item<double>();
        EXPECT_TRUE(std::isfinite(norm)) << p.key();
        EXPECT_GT(norm, 0.0) << "zero gradient at " << p.key();
    }
}

inline double maxAbsDiff(const torch::Tensor& a, const torch::Tensor& b) {
    return (a - b).abs().max().item<double>();
}

// Masks with the given valid prefix lengths.
inline torch::Tensor prefixMask(const std::vector<int64_t>& lengths, int64_t total) {
    torch::Tensor mask = torch::zeros({static_cast<int64_t>(lengths.size()), total}, torch::kBool);
    for (size_t i = 0; i < lengths.size(); ++i)
        mask[static_cast<int64_t>(i)].slice(0, 0, lengths[i]).fill_(true);
    return mask;
}

}  // namespace come::model::test
