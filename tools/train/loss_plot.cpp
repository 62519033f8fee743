#include "train/loss_plot.hpp"

#include <algorithm>

namespace come::train {

Image plotLosses(const std::vector<LogRecord>& records, const PlotOptions& options) {
    // The curves in a stable order: train losses, then validation losses (drawn with dots: they
    // are sampled sparsely), by name.
    std::vector<ChartSeries> train, val;
    auto seriesFor = [](std::vector<ChartSeries>& list, const std::string& label) -> ChartSeries& {
        for (auto& s : list)
            if (s.label == label) return s;
        list.push_back({label, {}, false});
        return list.back();
    };
    auto add = [&](const std::map<std::string, double>& values, double step, bool validation) {
        for (const auto& [name, v] : values) {
            if (!options.only.empty() &&
                std::find(options.only.begin(), options.only.end(), name) == options.only.end())
                continue;
            auto& s = seriesFor(validation ? val : train, (validation ? "val " : "train ") + name);
            s.markers = validation;
            s.points.emplace_back(step, v);
        }
    };
    for (const auto& r : records) {
        add(r.train, static_cast<double>(r.step), false);
        add(r.val, static_cast<double>(r.step), true);
    }
    train.insert(train.end(), val.begin(), val.end());
    ChartOptions chart;
    chart.width = options.width;
    chart.height = options.height;
    chart.logY = options.logScale;
    chart.title = options.title;
    chart.xLabel = "step";
    chart.yLabel = "loss";
    return lineChart(train, chart);
}

void saveLossPlot(const std::vector<LogRecord>& records, const std::filesystem::path& path,
                  const PlotOptions& options) {
    savePng(plotLosses(records, options), path);
}

}  // namespace come::train
