#pragma once
// ComputeOptions resolved against this LibTorch and machine: one parser for every front end
// (the C ABI's load params, the CLI's --device / --precision, the viewer's dropdown, training).
#include <stdexcept>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "runtime/compute_options.hpp"

namespace come {

// A device or precision that is valid but not available here (no CUDA in this build or on this
// machine, a device index past the last GPU, float16 on the CPU).
class DeviceUnavailable : public std::invalid_argument {
  public:
    using std::invalid_argument::invalid_argument;
};

struct ComputePlacement {
    torch::Device device = torch::kCPU;
    torch::ScalarType dtype = torch::kFloat32;
};

// Whether this LibTorch has CUDA and sees at least one device (false on a CPU-only build).
bool cudaAvailable();
int cudaDeviceCount();
// Why there is no CUDA device: this LibTorch lacks CUDA, or the machine shows no GPU.
std::string cudaAbsence();

// `name` as a device; `where` names the option in errors. Throws std::invalid_argument for an
// unknown name, DeviceUnavailable for "cuda" where this build or machine has no CUDA device or
// an index out of range.
torch::Device resolveDevice(const std::string& name, const std::string& where = "device");
// Throws std::invalid_argument naming `where` for an unknown precision.
torch::ScalarType parsePrecision(const std::string& name, const std::string& where = "precision");
// Both, checked together: float16 needs a CUDA device (DeviceUnavailable on the CPU, where
// LibTorch 1.13 lacks half matrix products), bfloat16 runs anywhere.
ComputePlacement resolveCompute(const ComputeOptions& options, const std::string& where = "");

// "cpu", "cuda:0", ...; "float32", "float16", "bfloat16".
std::string deviceName(const torch::Device& device);
std::string precisionName(torch::ScalarType dtype);
// The devices a user can pick here: "auto", "cpu", then "cuda:0" .. "cuda:N-1".
std::vector<std::string> selectableDevices();

}  // namespace come
