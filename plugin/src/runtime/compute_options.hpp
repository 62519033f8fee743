#pragma once
// Where a model runs, as the user names it (no LibTorch here: the viewer's and the CLI's
// option parsing include it): the device ("auto", "cpu", "cuda", "cuda:N") and the precision of
// the diffusion networks ("float32", "float16", "bfloat16"). runtime/compute_device resolves it.
#include <string>

namespace come {

inline constexpr const char* kDeviceNames = "auto, cpu, cuda, cuda:N";
inline constexpr const char* kPrecisionNames = "float32, float16, bfloat16";

struct ComputeOptions {
    // "auto": the first CUDA device when there is one, else the CPU.
    std::string device = "auto";
    // Of the ccDIT and the ControlNet; the decoder stays in float32.
    std::string precision = "float32";
};

}  // namespace come
