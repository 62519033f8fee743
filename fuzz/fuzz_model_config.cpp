// A model directory's config.json (MoCMAE, ccDIT, ControlNet hyperparameters); whatever loads
// must save and load back to the same JSON.
#include "fuzz_support.hpp"
#include "model/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace come;
    fuzz::expectOnlyRuntimeErrors([&] {
        const auto config = model::loadModelConfig(fuzz::writeInput(fuzz::bytes(data, size), "config.json"));
        const auto back = model::modelConfigFromJson(model::toJson(config));
        if (model::toJson(back) != model::toJson(config)) fuzz::broken("config round trip");
    });
    return 0;
}
