#include "train/loss_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace come::train {

namespace {

struct Series {
    std::string label;
    bool validation = false;
    std::vector<std::pair<double, double>> points;  // (step, value)
    Rgb color;
};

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

bool wanted(const PlotOptions& options, const std::string& name) {
    return options.only.empty() ||
           std::find(options.only.begin(), options.only.end(), name) != options.only.end();
}

}  // namespace

Image plotLosses(const std::vector<LogRecord>& records, const PlotOptions& options) {
    // Gather the curves in a stable order: train losses, then validation losses, by name.
    std::vector<Series> series;
    auto seriesFor = [&](const std::string& name, bool validation) -> Series& {
        const std::string label = (validation ? "val " : "train ") + name;
        for (auto& s : series)
            if (s.label == label) return s;
        series.push_back({label, validation, {}, {}});
        return series.back();
    };
    double xMin = std::numeric_limits<double>::infinity(), xMax = -xMin, yMin = xMin, yMax = -xMin;
    auto add = [&](const std::map<std::string, double>& values, double step, bool validation) {
        for (const auto& [name, v] : values) {
            if (!wanted(options, name)) continue;
            auto& s = seriesFor(name, validation);
            if (!std::isfinite(v) || (options.logScale && v <= 0.0)) continue;
            const double y = options.logScale ? std::log10(v) : v;
            s.points.emplace_back(step, y);
            xMin = std::min(xMin, step), xMax = std::max(xMax, step);
            yMin = std::min(yMin, y), yMax = std::max(yMax, y);
        }
    };
    for (const auto& r : records) {
        add(r.train, static_cast<double>(r.step), false);
        add(r.val, static_cast<double>(r.step), true);
    }
    if (!std::isfinite(xMin)) throw std::runtime_error("loss plot: no finite loss values to draw");
    std::stable_sort(series.begin(), series.end(),
                     [](const Series& a, const Series& b) { return a.validation < b.validation; });
    for (size_t i = 0; i < series.size(); ++i)
        series[i].color = kPalette[i % (sizeof kPalette / sizeof kPalette[0])];

    if (xMax - xMin < 1.0) xMax = xMin + 1.0;
    if (yMax - yMin < 1e-9) {
        const double pad = options.logScale ? 0.5 : std::max(std::fabs(yMax) * 0.1, 1e-3);
        yMin -= pad, yMax += pad;
    }
    const double yPad = 0.04 * (yMax - yMin);
    yMin -= yPad, yMax += yPad;

    Image image(options.width, options.height, colors::kWhite);
    const float left = 78, right = static_cast<float>(options.width) - 24, top = 40,
                bottom = static_cast<float>(options.height) - 56;
    if (right - left < 50 || bottom - top < 50)
        throw std::runtime_error("loss plot: image too small");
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
    if (options.logScale && yMax - yMin >= 1.0) {
        const double step = std::max(1.0, std::ceil((yMax - yMin) / 8));
        for (double e = std::ceil(yMin); e <= yMax; e += step) yTicks.push_back(e);
    } else {
        // Linear ticks in value space (log axis: a narrow range inside one decade).
        const double lo = options.logScale ? std::pow(10.0, yMin) : yMin;
        const double hi = options.logScale ? std::pow(10.0, yMax) : yMax;
        const double step = niceStep(hi - lo, 6);
        for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step)
            if (!options.logScale || v > 0) yTicks.push_back(options.logScale ? std::log10(v) : v);
    }
    for (double y : yTicks) {
        image.drawLine(left, py(y), right, py(y), colors::kLightGrey, 1.0f, false);
        const auto label = formatTick(options.logScale ? std::pow(10.0, y) : y);
        image.drawText(left - 8 - Image::textWidth(label, 1.5f), py(y) - 5, label, colors::kBlack,
                       1.5f);
    }
    image.drawRect(left, top, right, bottom, colors::kBlack, 1.0f);
    image.drawText((left + right) / 2 - Image::textWidth("step", 1.5f) / 2, bottom + 30, "step",
                   colors::kBlack, 1.5f);
    const std::string yLabel = options.logScale ? "loss (log)" : "loss";
    image.drawText(8, top - 22, yLabel, colors::kBlack, 1.5f);
    image.drawText((left + right) / 2 - Image::textWidth(options.title, 2.0f) / 2, 10,
                   options.title, colors::kBlack, 2.0f);

    // Curves: training as lines, validation as lines with dots (it is sampled sparsely).
    for (const auto& s : series) {
        for (size_t i = 1; i < s.points.size(); ++i)
            image.drawLine(px(s.points[i - 1].first), py(s.points[i - 1].second),
                           px(s.points[i].first), py(s.points[i].second), s.color,
                           s.validation ? 2.5f : 1.8f);
        if (s.validation || s.points.size() == 1)
            for (const auto& [x, y] : s.points) image.fillCircle(px(x), py(y), 3.5f, s.color);
    }

    // Legend, top right inside the plot.
    float legendWidth = 0;
    for (const auto& s : series)
        legendWidth = std::max(legendWidth, Image::textWidth(s.label, 1.5f));
    const float lx = right - legendWidth - 48, ly = top + 10, lineH = 18;
    image.fillRect(lx - 8, ly - 6, right - 8, ly + lineH * static_cast<float>(series.size()) + 2,
                   colors::kWhite);
    image.drawRect(lx - 8, ly - 6, right - 8, ly + lineH * static_cast<float>(series.size()) + 2,
                   colors::kGrey);
    for (size_t i = 0; i < series.size(); ++i) {
        const float y = ly + lineH * static_cast<float>(i) + 5;
        image.drawLine(lx, y, lx + 24, y, series[i].color, 2.5f);
        image.drawText(lx + 30, y - 5, series[i].label, colors::kBlack, 1.5f);
    }
    return image;
}

void saveLossPlot(const std::vector<LogRecord>& records, const std::filesystem::path& path,
                  const PlotOptions& options) {
    savePng(plotLosses(records, options), path);
}

}  // namespace come::train
