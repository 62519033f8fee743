#pragma once
// NumPy .npy files (format versions 1-3): the exchange format of HumanML3D's features and joints.
// Reading is strict and bounded (never trusts the header); writing is float32, C order, atomic.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "come/skeleton/humanml3d.hpp"

namespace come {

struct NpyArray {
    std::vector<int64_t> shape;
    std::vector<float> data;  // C order; float64 files are narrowed to float
};

// Parses the bytes of a .npy file. Accepts '<f4' and '<f8' (and '|'/'=' byte order on a
// little-endian host), C order only. Any other input throws std::runtime_error naming
// `nameForErrors` and the offending field; it never crashes.
NpyArray parseNpy(std::string_view bytes, const std::string& nameForErrors);
NpyArray readNpy(const std::filesystem::path& path, size_t maxBytes = size_t(2) << 30);
// Writes float32 '<f4', C order, through writeFileAtomically. `shape` entries must be >= 0.
void writeNpy(const std::filesystem::path& path, const std::vector<int64_t>& shape,
              const float* data);

// Checks the HumanML3D layouts: features (T, 263), joints (T, 22, 3); T >= 1, values finite.
FeatureClip featureClipFromNpy(const NpyArray& array, const std::string& nameForErrors);
JointClip jointClipFromNpy(const NpyArray& array, const std::string& nameForErrors);
FeatureClip readFeatureClip(const std::filesystem::path& path);
JointClip readJointClip(const std::filesystem::path& path);
void writeFeatureClip(const std::filesystem::path& path, const FeatureClip& clip);
void writeJointClip(const std::filesystem::path& path, const JointClip& clip);

}  // namespace come
