#pragma once
// HumanML3D's feature normalisation: (x - Mean) / Std with Std averaged within each of the 7
// column groups (columns::kGroups), so columns of one kind share one scale.
#include <filesystem>
#include <vector>

#include "come/skeleton/humanml3d.hpp"

namespace come {

struct NormalizationStats {
    std::vector<float> mean, std;  // kFeatureDim each
};

// Per-column mean over all frames of all clips; per-column (population) standard deviation,
// then replaced within each group by the group's mean standard deviation. Throws on no frames.
NormalizationStats computeNormalizationStats(const std::vector<const FeatureClip*>& clips);

// Loads (263,) float32/float64 Mean.npy and Std.npy; rejects non-finite or non-positive std.
NormalizationStats loadNormalizationStats(const std::filesystem::path& meanNpy,
                                          const std::filesystem::path& stdNpy);
void saveNormalizationStats(const NormalizationStats& stats, const std::filesystem::path& meanNpy,
                            const std::filesystem::path& stdNpy);
// Writes dir/Mean.npy and dir/Std.npy (creating dir).
void saveNormalizationStats(const NormalizationStats& stats, const std::filesystem::path& dir);

void normalize(FeatureClip& clip, const NormalizationStats& stats);
void denormalize(FeatureClip& clip, const NormalizationStats& stats);

}  // namespace come
