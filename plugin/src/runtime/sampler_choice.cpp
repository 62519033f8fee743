#include <stdexcept>
#include <string>

#include "runtime/generator.hpp"

namespace come {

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
        case SamplerChoice::kLcm:
            return "lcm";
    }
    return "unknown";
}

namespace {
std::string allNames() {
    std::string names;
    for (SamplerChoice c : kSamplerChoices)
        names += (names.empty() ? "" : ", ") + samplerChoiceName(c);
    return names;
}
}  // namespace

SamplerChoice parseSamplerChoice(const std::string& name) {
    for (SamplerChoice c : kSamplerChoices)
        if (name == samplerChoiceName(c)) return c;
    throw std::invalid_argument("sampler '" + name + "' is not one of " + allNames());
}

SamplerChoice samplerChoiceAt(int index) {
    if (index < 0 || index >= static_cast<int>(kSamplerChoices.size()))
        throw std::invalid_argument("sampler " + std::to_string(index) + " is not 0.." +
                                    std::to_string(kSamplerChoices.size() - 1) + " (" + allNames() +
                                    ")");
    return kSamplerChoices[static_cast<size_t>(index)];
}

}  // namespace come
