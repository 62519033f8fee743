#pragma once
// `--heading` of `come generate` (auto, or degrees) and `come export` (degrees): which way a clip
// faces at its start (runtime/start_heading).
#include <string>

#include "come/args.hpp"
#include "runtime/generator.hpp"

namespace come::cli {

// --heading DEGREES (0 faces +Z, 90 faces +X; within one turn either way) as radians, or 0
// without the option.
float headingRadians(const Args& args);
// --heading auto|DEGREES into `request` (without the option: auto).
void applyHeadingOption(const Args& args, GenerationRequest& request);

}  // namespace come::cli
