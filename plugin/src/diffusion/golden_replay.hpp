#pragma once
// Replays reference files (../shared/golden/diffusion format) through this implementation and
// measures the largest deviation. A deviation is |ours - reference| divided by
// max(1, largest |reference| of that quantity): absolute for O(1) values, relative for Euler's
// O(4096) early samples.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "diffusion/golden_file.hpp"

namespace come::diffusion {

constexpr double kGoldenTolerance = 5e-6;

struct Deviation {
    double value = 0.0;
    std::string where;                             // the worst field, e.g. "steps[3].prev_sample"
    void update(double v, const std::string& at);  // NaN counts as infinitely bad
};

struct GoldenEntry {
    std::string name;  // "label float64", "label float32", or a schedule field
    Deviation deviation;
};

struct GoldenReport {
    std::vector<GoldenEntry> entries;
    double maxDeviation() const;
};

GoldenReport replayGoldenSamplerFile(const GoldenSamplerFile& file);
// schedule.json: the training schedule tables.
GoldenReport checkGoldenScheduleFile(const nlohmann::json& document, const std::string& name);
// Either kind of file, recognised by its fields.
GoldenReport checkGoldenFile(const std::filesystem::path& path);

}  // namespace come::diffusion
