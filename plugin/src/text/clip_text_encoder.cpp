#include "text/clip_text_encoder.hpp"

#include <stdexcept>

#include "text/clip_weights.hpp"

namespace come::text {

ClipTextEncoder::ClipTextEncoder(ClipTokenizer tokenizer, ClipTextTransformer model)
    : tokenizer_(std::move(tokenizer)), model_(std::move(model)) {
    if (tokenizer_.vocabSize() != model_->config().vocabSize)
        throw std::runtime_error(
            "CLIP: tokenizer vocabulary " + std::to_string(tokenizer_.vocabSize()) +
            " does not match the text tower's " + std::to_string(model_->config().vocabSize));
    model_->eval();
}

std::unique_ptr<ClipTextEncoder> ClipTextEncoder::load(const std::filesystem::path& mergesFile,
                                                       const std::filesystem::path& weights,
                                                       const ClipTextConfig& config) {
    auto tokenizer = ClipTokenizer::fromFile(mergesFile);
    ClipTextTransformer model(config);
    loadClipTextWeights(model, weights);
    return std::make_unique<ClipTextEncoder>(std::move(tokenizer), std::move(model));
}

torch::Tensor ClipTextEncoder::tokenize(const std::vector<std::string>& prompts) const {
    if (prompts.empty() || prompts.size() > kMaxPromptsPerBatch)
        throw std::runtime_error("CLIP: batch of " + std::to_string(prompts.size()) +
                                 " prompts (1.." + std::to_string(kMaxPromptsPerBatch) +
                                 " allowed)");
    const int64_t context = model_->config().contextLength;
    auto tokens = torch::zeros({int64_t(prompts.size()), context}, torch::kInt64);
    auto acc = tokens.accessor<int64_t, 2>();
    for (size_t i = 0; i < prompts.size(); ++i) {
        std::vector<int32_t> ids;
        try {
            ids = tokenizer_.tokenize(prompts[i], int(context), /*truncate=*/true);
        } catch (const std::runtime_error& e) {
            throw std::runtime_error("CLIP: prompt " + std::to_string(i) + ": " + e.what());
        }
        for (int64_t j = 0; j < context; ++j) acc[int64_t(i)][j] = ids[size_t(j)];
    }
    return tokens;
}

TextEncoding ClipTextEncoder::encode(const std::vector<std::string>& prompts) const {
    torch::NoGradGuard noGrad;
    ClipTextTransformer model = model_;  // shares the module; forward is not const
    const auto device = model->parameters().front().device();
    const auto tokens = tokenize(prompts).to(device);
    const auto out = model->forward(tokens);
    const int64_t longest = out.eotIndex.max().item<int64_t>() + 1;
    TextEncoding result;
    result.sentence = out.sentence;
    result.words = out.features.slice(1, 0, longest).contiguous();
    result.wordMask =
        torch::arange(longest, out.eotIndex.options()).unsqueeze(0) <= out.eotIndex.unsqueeze(1);
    result.words = result.words * result.wordMask.unsqueeze(-1).to(result.words.dtype());
    result.unknownWords.assign(prompts.size(), {});
    return result;
}

}  // namespace come::text
