#include "eval/scatter_plot.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace come::eval {
namespace {

// Distinct colours: evenly spaced hues at two lightness levels.
Rgb paletteColor(size_t i) {
    const double hue = std::fmod(static_cast<double>(i) * 0.61803398875, 1.0) * 6.0;
    const double v = i % 2 == 0 ? 0.85 : 0.6;
    const double s = 0.75;
    const int sector = static_cast<int>(hue);
    const double f = hue - sector;
    const double p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
    double r = v, g = t, b = p;
    switch (sector % 6) {
        case 1:
            r = q;
            g = v;
            b = p;
            break;
        case 2:
            r = p;
            g = v;
            b = t;
            break;
        case 3:
            r = p;
            g = q;
            b = v;
            break;
        case 4:
            r = t;
            g = p;
            b = v;
            break;
        case 5:
            r = v;
            g = p;
            b = q;
            break;
        default:
            break;
    }
    return {static_cast<uint8_t>(r * 255), static_cast<uint8_t>(g * 255),
            static_cast<uint8_t>(b * 255)};
}

}  // namespace

torch::Tensor pca2d(const torch::Tensor& xIn) {
    if (!xIn.defined() || xIn.dim() != 2 || xIn.size(0) < 2 || xIn.size(1) < 2)
        throw std::invalid_argument("pca2d: expected (N, D) with N, D >= 2");
    const torch::Tensor x = xIn.to(torch::kFloat64);
    const torch::Tensor centred = x - x.mean(0);
    const torch::Tensor cov = centred.t().matmul(centred) / static_cast<double>(x.size(0) - 1);
    auto [values, vectors] = torch::linalg_eigh(cov, "L");  // ascending
    const int64_t d = x.size(1);
    torch::Tensor comps = torch::stack({vectors.select(1, d - 1), vectors.select(1, d - 2)}, 1);
    for (int64_t c = 0; c < 2; ++c) {
        const torch::Tensor col = comps.select(1, c);
        const int64_t arg = col.abs().argmax().item<int64_t>();
        if (col[arg].item<double>() < 0) comps.select(1, c).mul_(-1.0);
    }
    return centred.matmul(comps);
}

Image scatterPlot(const torch::Tensor& pointsIn, const std::vector<int64_t>& labels,
                  const std::vector<std::string>& names, const std::string& title, int width,
                  int height) {
    if (!pointsIn.defined() || pointsIn.dim() != 2 || pointsIn.size(1) != 2 ||
        pointsIn.size(0) != static_cast<int64_t>(labels.size()))
        throw std::invalid_argument("scatterPlot: expected (N, 2) points and N labels");
    if (names.empty() || names.size() > 64)
        throw std::invalid_argument("scatterPlot: 1 to 64 label names");
    for (int64_t l : labels)
        if (l < 0 || l >= static_cast<int64_t>(names.size()))
            throw std::invalid_argument("scatterPlot: label out of range");
    Image image(width, height, colors::kWhite);
    const torch::Tensor p = pointsIn.to(torch::kFloat64);
    const float legendWidth = 220.0f, margin = 40.0f, top = 50.0f;
    const float plotW = static_cast<float>(width) - legendWidth - 2 * margin;
    const float plotH = static_cast<float>(height) - top - margin;
    if (plotW < 50 || plotH < 50) throw std::invalid_argument("scatterPlot: image too small");
    image.drawText(margin, 15.0f, title, colors::kBlack, 2.0f);
    image.drawRect(margin, top, margin + plotW, top + plotH, colors::kGrey);
    if (p.size(0) > 0) {
        const double minX = p.select(1, 0).min().item<double>(),
                     maxX = p.select(1, 0).max().item<double>();
        const double minY = p.select(1, 1).min().item<double>(),
                     maxY = p.select(1, 1).max().item<double>();
        const double spanX = std::max(maxX - minX, 1e-12), spanY = std::max(maxY - minY, 1e-12);
        auto acc = p.accessor<double, 2>();
        for (int64_t i = 0; i < p.size(0); ++i) {
            const float x =
                margin + 8.0f + static_cast<float>((acc[i][0] - minX) / spanX) * (plotW - 16.0f);
            const float y = top + plotH - 8.0f -
                            static_cast<float>((acc[i][1] - minY) / spanY) * (plotH - 16.0f);
            image.fillCircle(x, y, 3.5f,
                             paletteColor(static_cast<size_t>(labels[static_cast<size_t>(i)])));
        }
    }
    const float lx = static_cast<float>(width) - legendWidth;
    for (size_t i = 0; i < names.size(); ++i) {
        const float ly = top + 8.0f + static_cast<float>(i) * 16.0f;
        if (ly > static_cast<float>(height) - 16.0f) break;
        image.fillCircle(lx + 6.0f, ly + 5.0f, 5.0f, paletteColor(i));
        image.drawText(lx + 18.0f, ly, names[i].substr(0, 30), colors::kBlack, 1.5f);
    }
    return image;
}

}  // namespace come::eval
