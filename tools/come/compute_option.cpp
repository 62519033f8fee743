#include "come/compute_option.hpp"

namespace come::cli {

namespace {

// Runs `check`: a name it does not know is the user's typo (UsageError); a device this build or
// machine lacks stays a DeviceUnavailable.
template <typename Check>
void asUsageError(Check&& check) {
    try {
        check();
    } catch (const DeviceUnavailable&) {
        throw;
    } catch (const std::invalid_argument& e) {
        throw UsageError(e.what());
    }
}

}  // namespace

ComputeOptions computeOptions(const Args& args) {
    ComputeOptions options;
    options.device = args.str("device", options.device);
    options.precision = args.str("precision", options.precision);
    asUsageError([&] { resolveCompute(options, "--device / --precision"); });
    return options;
}

ComputePlacement computePlacement(const Args& args) {
    return resolveCompute(computeOptions(args));
}

std::string trainingDevice(const std::string& name) {
    if (name == "auto") return cudaAvailable() ? "cuda" : "cpu";
    asUsageError([&] { resolveDevice(name, "--device"); });
    return name;
}

}  // namespace come::cli
