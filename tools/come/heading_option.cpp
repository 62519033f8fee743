#include "come/heading_option.hpp"

#include <cmath>

namespace come::cli {

float headingRadians(const Args& args) {
    if (!args.has("heading")) return 0.0f;
    const double degrees = args.number("heading");
    if (!std::isfinite(degrees) || std::abs(degrees) > 360.0)
        throw UsageError("--heading must be auto or degrees within -360..360");
    return static_cast<float>(degrees * 3.14159265358979 / 180.0);
}

void applyHeadingOption(const Args& args, GenerationRequest& request) {
    if (args.str("heading", "auto") == "auto") {
        request.headingChoice = HeadingChoice::kAuto;
        return;
    }
    request.headingChoice = HeadingChoice::kFixed;
    request.heading = headingRadians(args);
}

}  // namespace come::cli
