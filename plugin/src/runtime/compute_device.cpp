#include "runtime/compute_device.hpp"

#include <torch/cuda.h>
#include <torch/version.h>

#include <cctype>
#include <stdexcept>

namespace come {

namespace {

std::string prefixed(const std::string& where, const std::string& message) {
    return where.empty() ? message : where + ": " + message;
}

}  // namespace

std::string cudaAbsence() {
#ifdef COME_TORCH_CUDA
    return "no CUDA device is visible (LibTorch " TORCH_VERSION
           " with CUDA; check the driver and CUDA_VISIBLE_DEVICES)";
#else
    return "this build's LibTorch (" TORCH_VERSION ") has no CUDA";
#endif
}

bool cudaAvailable() {
    return torch::cuda::is_available();
}

int cudaDeviceCount() {
    return cudaAvailable() ? static_cast<int>(torch::cuda::device_count()) : 0;
}

torch::Device resolveDevice(const std::string& name, const std::string& where) {
    if (name.empty() || name == "auto")
        return cudaAvailable() ? torch::Device(torch::kCUDA, 0) : torch::Device(torch::kCPU);
    if (name == "cpu") return torch::kCPU;
    int index = 0;
    if (name != "cuda") {
        const std::string digits = name.rfind("cuda:", 0) == 0 ? name.substr(5) : std::string();
        bool numeric = !digits.empty() && digits.size() <= 3;
        for (char c : digits) numeric = numeric && std::isdigit(static_cast<unsigned char>(c));
        if (!numeric)
            throw std::invalid_argument(
                prefixed(where, "unknown device \"" + name + "\" (use " + kDeviceNames + ")"));
        index = std::stoi(digits);
    }
    if (!cudaAvailable())
        throw DeviceUnavailable(
            prefixed(where, "device \"" + name + "\": " + cudaAbsence() + " (use cpu or auto)"));
    const int count = cudaDeviceCount();
    if (index >= count)
        throw DeviceUnavailable(prefixed(
            where,
            "device \"" + name + "\": only " + std::to_string(count) + " CUDA device(s) here"));
    return torch::Device(torch::kCUDA, static_cast<c10::DeviceIndex>(index));
}

torch::ScalarType parsePrecision(const std::string& name, const std::string& where) {
    if (name.empty() || name == "float32") return torch::kFloat32;
    if (name == "float16") return torch::kFloat16;
    if (name == "bfloat16") return torch::kBFloat16;
    throw std::invalid_argument(
        prefixed(where, "unknown precision \"" + name + "\" (use " + kPrecisionNames + ")"));
}

ComputePlacement resolveCompute(const ComputeOptions& options, const std::string& where) {
    ComputePlacement p;
    p.device = resolveDevice(options.device, where.empty() ? "device" : where + ".device");
    p.dtype = parsePrecision(options.precision, where.empty() ? "precision" : where + ".precision");
    if (p.dtype == torch::kFloat16 && !p.device.is_cuda())
        throw DeviceUnavailable(
            prefixed(where.empty() ? "precision" : where + ".precision",
                     "float16 needs a CUDA device (on the CPU use bfloat16 or float32)"));
    return p;
}

std::string deviceName(const torch::Device& device) {
    if (device.is_cpu()) return "cpu";
    return "cuda:" + std::to_string(device.has_index() ? device.index() : 0);
}

std::string precisionName(torch::ScalarType dtype) {
    switch (dtype) {
        case torch::kFloat16:
            return "float16";
        case torch::kBFloat16:
            return "bfloat16";
        default:
            return "float32";
    }
}

std::vector<std::string> selectableDevices() {
    std::vector<std::string> names = {"auto", "cpu"};
    for (int i = 0; i < cudaDeviceCount(); ++i) names.push_back("cuda:" + std::to_string(i));
    return names;
}

}  // namespace come
