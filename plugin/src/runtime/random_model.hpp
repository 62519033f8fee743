#pragma once
// A complete model directory with random weights, for integration tests of engines and of the
// plugin itself: every file, shape and code path of a trained model, none of its quality.
// Weights are perturbed away from their zero initialisations so outputs depend on the inputs.
#include <cstdint>
#include <string>
#include <vector>

#include "runtime/model_directory.hpp"

namespace come {

struct RandomModelOptions {
    std::string config = "tiny";  // a named model configuration (model/config.hpp)
    uint64_t seed = 0;
    bool withControlNet = true;
    bool withStudent = true;            // a distilled student (sampler lcm) beside the ccDIT
    std::vector<std::string> captions;  // vocabulary source; a small built-in set when empty
};

ModelDirectoryContents makeRandomModel(const RandomModelOptions& options);

}  // namespace come
