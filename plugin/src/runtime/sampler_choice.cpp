#include <stdexcept>

#include "runtime/generator.hpp"

namespace come {

SamplerChoice parseSamplerChoice(const std::string& name) {
    if (name == "dpmpp-sde") return SamplerChoice::kDpmppSde;
    if (name == "dpmpp-ode") return SamplerChoice::kDpmppOde;
    if (name == "ddim") return SamplerChoice::kDdim;
    if (name == "ddpm") return SamplerChoice::kDdpm;
    throw std::invalid_argument("sampler '" + name +
                                "' is not one of dpmpp-sde, dpmpp-ode, ddim, ddpm");
}

std::string samplerChoiceName(SamplerChoice choice) {
    switch (choice) {
        case SamplerChoice::kDpmppSde:
            return "dpmpp-sde";
        case SamplerChoice::kDpmppOde:
            return "dpmpp-ode";
        case SamplerChoice::kDdim:
            return "ddim";
        case SamplerChoice::kDdpm:
            return "ddpm";
    }
    return "unknown";
}

}  // namespace come
