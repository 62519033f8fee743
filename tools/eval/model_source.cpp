#include "eval/model_source.hpp"

#include <algorithm>
#include <stdexcept>

#include "tensor/feature_tensors.hpp"

namespace come::eval {

MotionSource modelMotionSource(const LoadedModel& model, ModelSourceOptions options,
                               std::function<void(int64_t)> onGenerated) {
    if (options.batch < 1 || options.batch > 1024)
        throw std::invalid_argument("generation batch must be in 1..1024");
    const LoadedModel* m = &model;
    return [m, options, onGenerated](const std::vector<std::string>& captions,
                                     const std::vector<int>& frames, uint64_t seed) {
        const int factor = 1 << m->manifest.config.mocmae.downsampleLayers;
        const int maxFrames = static_cast<int>(m->manifest.config.mocmae.maxFrames);
        std::vector<FeatureClip> out;
        for (size_t begin = 0; begin < captions.size();
             begin += static_cast<size_t>(options.batch)) {
            const size_t end =
                std::min(captions.size(), begin + static_cast<size_t>(options.batch));
            LatentBatchRequest request;
            for (size_t i = begin; i < end; ++i) {
                request.prompts.push_back(captions[i]);
                int f = std::min(frames[i], maxFrames) / factor * factor;
                request.frames.push_back(std::max(f, factor));
            }
            request.cfgScale = options.cfgScale;
            request.steps = options.steps;
            request.sampler = options.sampler;
            request.seed = seed + begin;  // each batch its own noise
            torch::NoGradGuard noGrad;
            const LatentBatchResult result = generateBatch(*m, request);
            for (size_t i = 0; i < request.frames.size(); ++i)
                out.push_back(
                    featureClipOf(result.features, static_cast<int64_t>(i), request.frames[i]));
            if (onGenerated) onGenerated(static_cast<int64_t>(request.frames.size()));
        }
        return out;
    };
}

}  // namespace come::eval
