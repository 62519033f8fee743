#pragma once
// A PNG plot of the training log: every train and validation loss against the step, with axes,
// ticks, labels and a legend (linear or logarithmic loss axis).
#include <filesystem>
#include <string>
#include <vector>

#include "come/skeleton/line_chart.hpp"
#include "train/training_log.hpp"

namespace come::train {

struct PlotOptions {
    int width = 960;
    int height = 540;
    bool logScale = true;  // losses span decades; a linear axis flattens everything but the start
    std::string title = "training loss";
    // Losses to draw (names in LogRecord::train / val); empty = all of them.
    std::vector<std::string> only;
};

// The plot as an image. Non-finite and (on a log axis) non-positive values are left out of the
// curves. Throws std::runtime_error when no record holds a drawable value.
Image plotLosses(const std::vector<LogRecord>& records, const PlotOptions& options = {});
// plotLosses written with savePng (atomic).
void saveLossPlot(const std::vector<LogRecord>& records, const std::filesystem::path& path,
                  const PlotOptions& options = {});

}  // namespace come::train
