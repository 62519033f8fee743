#include "come/skeleton/line_chart.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace come {
namespace {

const Rgb kPalette[] = {colors::kBlue,   colors::kRed,   {120, 60, 170}, colors::kGreen,
                        colors::kOrange, {20, 150, 160}, {170, 110, 40}, {90, 90, 90}};

// 1, 2 or 5 times a power of ten, near range / count: ticks people read at a glance.
double niceStep(double range, int count) {
    const double raw = range / std::max(count, 1);
    const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
    const double f = raw / magnitude;
    return magnitude * (f < 1.5 ? 1.0 : f < 3.5 ? 2.0 : f < 7.5 ? 5.0 : 10.0);
}

std::string formatTick(double v) {
    char buf[32];
    if (v != 0.0 && (std::fabs(v) < 1e-3 || std::fabs(v) >= 1e6))
        std::snprintf(buf, sizeof buf, "%.0e", v);
    else
        std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

}  // namespace

Image lineChart(const std::vector<ChartSeries>& input, const ChartOptions& options) {
    // Points in plot space (log10 of y on a log axis), drawable ones only.
    std::vector<std::vector<std::pair<double, double>>> curves(input.size());
    double xMin = std::numeric_limits<double>::infinity(), xMax = -xMin, yMin = xMin, yMax = -xMin;
    for (size_t s = 0; s < input.size(); ++s)
        for (const auto& [x, v] : input[s].points) {
            if (!std::isfinite(x) || !std::isfinite(v) || (options.logY && v <= 0.0)) continue;
            const double y = options.logY ? std::log10(v) : v;
            curves[s].emplace_back(x, y);
            xMin = std::min(xMin, x), xMax = std::max(xMax, x);
            yMin = std::min(yMin, y), yMax = std::max(yMax, y);
        }
    if (!std::isfinite(xMin)) throw std::runtime_error("line chart: no finite values to draw");
    if (xMax - xMin < 1e-12) xMin -= 0.5, xMax += 0.5;
    if (yMax - yMin < 1e-9) {
        const double pad = options.logY ? 0.5 : std::max(std::fabs(yMax) * 0.1, 1e-3);
        yMin -= pad, yMax += pad;
    }
    const double yPad = 0.04 * (yMax - yMin);
    yMin -= yPad, yMax += yPad;

    Image image(options.width, options.height, colors::kWhite);
    const float left = 78, right = static_cast<float>(options.width) - 24, top = 40,
                bottom = static_cast<float>(options.height) - 56;
    if (right - left < 50 || bottom - top < 50)
        throw std::runtime_error("line chart: image too small");
    auto px = [&](double x) {
        return left + static_cast<float>((x - xMin) / (xMax - xMin)) * (right - left);
    };
    auto py = [&](double y) {
        return bottom - static_cast<float>((y - yMin) / (yMax - yMin)) * (bottom - top);
    };

    // Grid and tick labels.
    const double xStep = niceStep(xMax - xMin, 8);
    for (double x = std::ceil(xMin / xStep) * xStep; x <= xMax + 1e-9 * xStep; x += xStep) {
        image.drawLine(px(x), top, px(x), bottom, colors::kLightGrey, 1.0f, false);
        const auto label = formatTick(x);
        image.drawText(px(x) - Image::textWidth(label, 1.5f) / 2, bottom + 8, label, colors::kBlack,
                       1.5f);
    }
    std::vector<double> yTicks;
    if (options.logY && yMax - yMin >= 1.0) {
        const double step = std::max(1.0, std::ceil((yMax - yMin) / 8));
        for (double e = std::ceil(yMin); e <= yMax; e += step) yTicks.push_back(e);
    } else {
        // Linear ticks in value space (log axis: a narrow range inside one decade).
        const double lo = options.logY ? std::pow(10.0, yMin) : yMin;
        const double hi = options.logY ? std::pow(10.0, yMax) : yMax;
        const double step = niceStep(hi - lo, 6);
        for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step)
            if (!options.logY || v > 0) yTicks.push_back(options.logY ? std::log10(v) : v);
    }
    for (double y : yTicks) {
        image.drawLine(left, py(y), right, py(y), colors::kLightGrey, 1.0f, false);
        const auto label = formatTick(options.logY ? std::pow(10.0, y) : y);
        image.drawText(left - 8 - Image::textWidth(label, 1.5f), py(y) - 5, label, colors::kBlack,
                       1.5f);
    }
    image.drawRect(left, top, right, bottom, colors::kBlack, 1.0f);
    image.drawText((left + right) / 2 - Image::textWidth(options.xLabel, 1.5f) / 2, bottom + 30,
                   options.xLabel, colors::kBlack, 1.5f);
    image.drawText(8, top - 22, options.yLabel + (options.logY ? " (log)" : ""), colors::kBlack,
                   1.5f);
    image.drawText((left + right) / 2 - Image::textWidth(options.title, 2.0f) / 2, 10,
                   options.title, colors::kBlack, 2.0f);

    const size_t paletteSize = sizeof kPalette / sizeof kPalette[0];
    for (size_t s = 0; s < curves.size(); ++s) {
        const Rgb color = kPalette[s % paletteSize];
        const auto& p = curves[s];
        for (size_t i = 1; i < p.size(); ++i)
            image.drawLine(px(p[i - 1].first), py(p[i - 1].second), px(p[i].first), py(p[i].second),
                           color, input[s].markers ? 2.5f : 1.8f);
        if (input[s].markers || p.size() == 1)
            for (const auto& [x, y] : p) image.fillCircle(px(x), py(y), 3.5f, color);
    }

    // Legend, top right inside the plot.
    float legendWidth = 0;
    for (const auto& s : input)
        legendWidth = std::max(legendWidth, Image::textWidth(s.label, 1.5f));
    const float lx = right - legendWidth - 48, ly = top + 10, lineH = 18;
    const float lb = ly + lineH * static_cast<float>(input.size()) + 2;
    image.fillRect(lx - 8, ly - 6, right - 8, lb, colors::kWhite);
    image.drawRect(lx - 8, ly - 6, right - 8, lb, colors::kGrey);
    for (size_t i = 0; i < input.size(); ++i) {
        const float y = ly + lineH * static_cast<float>(i) + 5;
        image.drawLine(lx, y, lx + 24, y, kPalette[i % paletteSize], 2.5f);
        image.drawText(lx + 30, y - 5, input[i].label, colors::kBlack, 1.5f);
    }
    return image;
}

}  // namespace come
