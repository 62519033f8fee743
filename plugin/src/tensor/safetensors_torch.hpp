#pragma once
// safetensors files <-> LibTorch tensors (CPU). The format itself is handled by come::io.
#include <torch/torch.h>

#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "io/safetensors.hpp"

namespace come {

using NamedTensors = std::vector<std::pair<std::string, torch::Tensor>>;

struct LoadedTensors {
    std::map<std::string, torch::Tensor> tensors;
    std::map<std::string, std::string> metadata;
};

// A contiguous CPU tensor holding a copy of `view` (F16/BF16 widened to float32 when asked).
torch::Tensor toTensor(const io::TensorView& view, bool widenToFloat32 = true);

// All tensors of a file, F16/BF16 widened to float32 unless `widenToFloat32` is false.
std::map<std::string, torch::Tensor> loadTensors(const std::filesystem::path& path,
                                                 bool widenToFloat32 = true);
// The same plus the file's __metadata__.
LoadedTensors loadTensorsWithMetadata(const std::filesystem::path& path,
                                      bool widenToFloat32 = true);

// The safetensors dtype of a scalar type; throws for types the format cannot hold.
io::DType toDType(torch::ScalarType type);
torch::ScalarType toScalarType(io::DType dtype);

// Writes tensors in the given order (atomically). Tensors may live on any device and be
// non-contiguous; they are copied to contiguous CPU memory first. With `storeHalf`, float32 and
// float64 tensors are stored as F16 (other types as they are). Names must be unique.
void saveTensors(const std::filesystem::path& path, const NamedTensors& tensors,
                 const std::map<std::string, std::string>& metadata = {}, bool storeHalf = false);

}  // namespace come
