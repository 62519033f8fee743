#pragma once
// A golden-format sampler file (DDIM trailing 7 steps with a float32 run, DPM-Solver++ SDE 7
// steps; shape [1, 5, 3]; toy model a=0.3, b=700, c=0.2, d=50) computed by an independent
// float64 reference implementation.
#include <nlohmann/json.hpp>

#include "diffusion/golden_file.hpp"

namespace come::test {

inline const std::vector<int64_t> kReferenceShape{1, 5, 3};
nlohmann::json makeGoldenReferenceFile();

}  // namespace come::test
