#pragma once
// Validated access to JSON documents: every failure names the document and the field path
// ("ddpm.json: runs[1].steps[4].model_output: ..."), and sizes are bounded by the caller.
#include <torch/torch.h>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace come::diffusion::jsonf {

// Thrown for malformed input; what() carries the path.
struct FormatError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

[[noreturn]] void fail(const std::string& path, const std::string& message);

const nlohmann::json& field(const nlohmann::json& object, const std::string& key,
                            const std::string& path);
const nlohmann::json* optionalField(const nlohmann::json& object, const std::string& key,
                                    const std::string& path);
const nlohmann::json& element(const nlohmann::json& array, size_t index, const std::string& path);
// An array with at most `maxSize` entries.
const nlohmann::json& array(const nlohmann::json& value, const std::string& path, size_t maxSize);

double number(const nlohmann::json& value, const std::string& path);  // finite
int64_t integer(const nlohmann::json& value, const std::string& path, int64_t min, int64_t max);
bool boolean(const nlohmann::json& value, const std::string& path);
std::string string(const nlohmann::json& value, const std::string& path);
std::vector<double> numbers(const nlohmann::json& value, const std::string& path, size_t maxSize);
// A nested list of exactly `shape`, as a float64 CPU tensor.
torch::Tensor tensor(const nlohmann::json& value, at::IntArrayRef shape, const std::string& path);

}  // namespace come::diffusion::jsonf
