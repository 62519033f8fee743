#pragma once
// Thrown when a progress callback asks a long loop (sampling) to stop; it leaves between steps,
// so no partial result escapes.
#include <stdexcept>

namespace come::diffusion {

struct Cancelled : std::runtime_error {
    Cancelled() : std::runtime_error("cancelled") {}
    using std::runtime_error::runtime_error;
};

}  // namespace come::diffusion
