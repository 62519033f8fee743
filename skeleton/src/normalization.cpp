// HumanML3D's Mean/Std (cal_mean_variance.ipynb): statistics in float64, std averaged per group.
#include "come/skeleton/normalization.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "come/skeleton/npy.hpp"

namespace come {
namespace {

void checkStats(const NormalizationStats& s, const char* what) {
    if (s.mean.size() != kFeatureDim || s.std.size() != kFeatureDim)
        throw std::runtime_error(std::string(what) + ": normalization stats must have " +
                                 std::to_string(kFeatureDim) + " entries");
}

void checkClip(const FeatureClip& c, const char* what) {
    if (c.frames < 0 || c.values.size() != static_cast<size_t>(c.frames) * kFeatureDim)
        throw std::runtime_error(std::string(what) + ": feature clip size does not match frames");
}

std::vector<float> loadVector(const std::filesystem::path& path, bool positive) {
    const NpyArray a = readNpy(path, 1 << 20);
    if (a.shape.size() != 1 || a.shape[0] != kFeatureDim)
        throw std::runtime_error(path.string() + ": expected shape (" +
                                 std::to_string(kFeatureDim) + ",)");
    for (size_t i = 0; i < a.data.size(); ++i) {
        if (!std::isfinite(a.data[i]) || (positive && !(a.data[i] > 0.0f)))
            throw std::runtime_error(
                path.string() + ": entry " + std::to_string(i) +
                (positive ? " is not a positive finite number" : " is not finite"));
    }
    return a.data;
}

}  // namespace

NormalizationStats computeNormalizationStats(const std::vector<const FeatureClip*>& clips) {
    std::vector<double> sum(kFeatureDim, 0.0);
    size_t frames = 0;
    for (const FeatureClip* c : clips) {
        if (!c) throw std::runtime_error("computeNormalizationStats: null clip");
        checkClip(*c, "computeNormalizationStats");
        for (int t = 0; t < c->frames; ++t)
            for (int k = 0; k < kFeatureDim; ++k) sum[k] += c->frame(t)[k];
        frames += static_cast<size_t>(c->frames);
    }
    if (frames == 0) throw std::runtime_error("computeNormalizationStats: no frames");
    std::vector<double> mean(kFeatureDim), var(kFeatureDim, 0.0);
    for (int k = 0; k < kFeatureDim; ++k) mean[k] = sum[k] / static_cast<double>(frames);
    // Two passes (sum of squared deviations) for accuracy; population variance like np.std.
    for (const FeatureClip* c : clips)
        for (int t = 0; t < c->frames; ++t)
            for (int k = 0; k < kFeatureDim; ++k) {
                const double d = c->frame(t)[k] - mean[k];
                var[k] += d * d;
            }
    NormalizationStats out;
    out.mean.resize(kFeatureDim);
    out.std.resize(kFeatureDim);
    for (int k = 0; k < kFeatureDim; ++k) out.mean[k] = static_cast<float>(mean[k]);
    for (const auto& [start, count] : columns::kGroups) {
        double groupStd = 0.0;
        for (int k = start; k < start + count; ++k)
            groupStd += std::sqrt(var[k] / static_cast<double>(frames));
        groupStd /= count;
        for (int k = start; k < start + count; ++k) out.std[k] = static_cast<float>(groupStd);
    }
    return out;
}

NormalizationStats loadNormalizationStats(const std::filesystem::path& meanNpy,
                                          const std::filesystem::path& stdNpy) {
    NormalizationStats s;
    s.mean = loadVector(meanNpy, false);
    s.std = loadVector(stdNpy, true);
    return s;
}

void saveNormalizationStats(const NormalizationStats& stats, const std::filesystem::path& meanNpy,
                            const std::filesystem::path& stdNpy) {
    checkStats(stats, "saveNormalizationStats");
    writeNpy(meanNpy, {kFeatureDim}, stats.mean.data());
    writeNpy(stdNpy, {kFeatureDim}, stats.std.data());
}

void saveNormalizationStats(const NormalizationStats& stats, const std::filesystem::path& dir) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw std::runtime_error(dir.string() + ": cannot create folder: " + ec.message());
    saveNormalizationStats(stats, dir / "Mean.npy", dir / "Std.npy");
}

void normalize(FeatureClip& clip, const NormalizationStats& stats) {
    checkStats(stats, "normalize");
    checkClip(clip, "normalize");
    for (int t = 0; t < clip.frames; ++t) {
        float* row = clip.frame(t);
        for (int k = 0; k < kFeatureDim; ++k) row[k] = (row[k] - stats.mean[k]) / stats.std[k];
    }
}

void denormalize(FeatureClip& clip, const NormalizationStats& stats) {
    checkStats(stats, "denormalize");
    checkClip(clip, "denormalize");
    for (int t = 0; t < clip.frames; ++t) {
        float* row = clip.frame(t);
        for (int k = 0; k < kFeatureDim; ++k) row[k] = row[k] * stats.std[k] + stats.mean[k];
    }
}

}  // namespace come
