#pragma once
// Reads a diffusers scheduler description (class name, resolved config, step() keyword
// arguments) into a SamplerConfig. Settings that change the numbers but are not implemented are
// errors naming the field, never silently ignored; absent keys take diffusers' defaults.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>

#include "diffusion/sampler_config.hpp"

namespace come::diffusion {

// `path` prefixes error messages (e.g. "file.json: runs[2]"); the fields are read from
// path + ".config" and path + ".step_kwargs".
SamplerConfig samplerConfigFromDiffusers(const std::string& schedulerClass,
                                         const nlohmann::json& config, int64_t numInferenceSteps,
                                         const nlohmann::json& stepKwargs, const std::string& path);

}  // namespace come::diffusion
