#pragma once
// A loaded generator model as the evaluation's motion source: captions are generated in
// batches through come::generateBatch (the same pipeline as come::Generator), lengths rounded
// down to the model's latent rate, each clip cut to its length.
#include <cstdint>
#include <functional>

#include "eval/t2m_protocol.hpp"
#include "runtime/latent_generation.hpp"

namespace come::eval {

struct ModelSourceOptions {
    int batch = 32;
    float cfgScale = 2.5f;
    int steps = 10;
    SamplerChoice sampler = kDefaultSampler;
};

// `onGenerated(n)` is called with the number of motions after each batch.
MotionSource modelMotionSource(const LoadedModel& model, ModelSourceOptions options,
                               std::function<void(int64_t)> onGenerated = {});

}  // namespace come::eval
