#pragma once
// Line charts for reports and training logs (loss curves, the sampler and CFG studies): several
// labelled series of (x, y) points with a grid, "nice" ticks, axis labels and a legend, on a
// linear or logarithmic y axis.
#include <string>
#include <utility>
#include <vector>

#include "come/skeleton/image.hpp"

namespace come {

struct ChartSeries {
    std::string label;
    std::vector<std::pair<double, double>> points;  // (x, y), drawn in order
    bool markers = false;                           // dots at the points and a thicker line
};

struct ChartOptions {
    int width = 960;
    int height = 540;
    bool logY = false;  // non-positive values are then left out
    std::string title, xLabel, yLabel;
};

// Series get the palette's colours in order. Non-finite points are left out. Throws
// std::runtime_error when no point is drawable or the image is too small for the axes.
Image lineChart(const std::vector<ChartSeries>& series, const ChartOptions& options);

}  // namespace come
