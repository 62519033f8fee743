#pragma once
// A 2-D view of latents for the report (the paper's Table 7 figure): PCA to two components and
// a PNG scatter coloured by label with a legend.
#include <torch/torch.h>

#include <string>
#include <vector>

#include "come/skeleton/image.hpp"

namespace come::eval {

// The rows of x (N, D) projected on their two leading principal components (N, 2), float64;
// component signs fixed so each component's largest-magnitude loading is positive.
torch::Tensor pca2d(const torch::Tensor& x);

// Points (N, 2) coloured by labels[i] (an index into `names`), axes scaled to fit, with a title
// and a legend of the names. Throws for mismatched sizes or more than 64 names.
Image scatterPlot(const torch::Tensor& points, const std::vector<int64_t>& labels,
                  const std::vector<std::string>& names, const std::string& title, int width = 900,
                  int height = 700);

}  // namespace come::eval
