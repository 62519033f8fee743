#include "come/compute_option.hpp"

namespace come::cli {

ComputeOptions computeOptions(const Args& args) {
    ComputeOptions options;
    options.device = args.str("device", options.device);
    options.precision = args.str("precision", options.precision);
    try {
        resolveCompute(options, "--device / --precision");
    } catch (const DeviceUnavailable&) {
        throw;
    } catch (const std::invalid_argument& e) {
        throw UsageError(e.what());
    }
    return options;
}

ComputePlacement computePlacement(const Args& args) {
    return resolveCompute(computeOptions(args));
}

std::string trainingDevice(const std::string& name) {
    if (name == "auto") return cudaAvailable() ? "cuda" : "cpu";
    try {
        resolveDevice(name, "--device");
    } catch (const DeviceUnavailable&) {
        throw;
    } catch (const std::invalid_argument& e) {
        throw UsageError(e.what());
    }
    return name;
}

}  // namespace come::cli
