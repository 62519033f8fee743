#include "text/default_text_encoder.hpp"

#include <stdexcept>

namespace come::text {

DefaultTextEncoder::DefaultTextEncoder(WordVocabulary vocabulary, DefaultTextModel model)
    : vocabulary_(std::move(vocabulary)), model_(std::move(model)) {
    if (model_->config().vocabSize != vocabulary_.size())
        throw std::runtime_error("default text encoder: model vocabulary of " +
                                 std::to_string(model_->config().vocabSize) +
                                 " does not match the word vocabulary of " +
                                 std::to_string(vocabulary_.size()));
}

DefaultTextBatch DefaultTextEncoder::prepare(const std::vector<std::string>& prompts) const {
    if (prompts.empty() || prompts.size() > kMaxPromptsPerBatch)
        throw std::runtime_error("default text encoder: batch of " +
                                 std::to_string(prompts.size()) + " prompts (1.." +
                                 std::to_string(kMaxPromptsPerBatch) + " allowed)");
    const size_t maxWords = size_t(model_->config().maxWords) - 1;  // <bos> takes one position
    std::vector<WordVocabulary::Encoded> encoded;
    DefaultTextBatch batch;
    size_t longest = 1;
    for (size_t i = 0; i < prompts.size(); ++i) {
        try {
            encoded.push_back(vocabulary_.encode(prompts[i]));
        } catch (const std::runtime_error& e) {
            throw std::runtime_error("default text encoder: prompt " + std::to_string(i) + ": " +
                                     e.what());
        }
        auto& e = encoded.back();
        if (e.ids.size() > maxWords) {
            // Unknown words among those kept, then every word that does not fit.
            e.unknown.clear();
            for (size_t j = 0; j < maxWords; ++j)
                if (e.ids[j] == WordVocabulary::kUnk) e.unknown.push_back(e.words[j]);
            e.unknown.insert(e.unknown.end(), e.words.begin() + long(maxWords), e.words.end());
            e.ids.resize(maxWords);
        }
        longest = std::max(longest, e.ids.size() + 1);
        batch.unknownWords.push_back(e.unknown);
    }
    const auto b = int64_t(prompts.size()), l = int64_t(longest);
    batch.ids = torch::full({b, l}, int64_t(WordVocabulary::kPad), torch::kInt64);
    batch.mask = torch::zeros({b, l}, torch::kBool);
    auto ids = batch.ids.accessor<int64_t, 2>();
    auto mask = batch.mask.accessor<bool, 2>();
    for (int64_t i = 0; i < b; ++i) {
        const auto& e = encoded[size_t(i)];
        ids[i][0] = WordVocabulary::kBos;
        mask[i][0] = true;
        for (size_t j = 0; j < e.ids.size(); ++j) {
            ids[i][int64_t(j) + 1] = e.ids[j];
            mask[i][int64_t(j) + 1] = true;
        }
    }
    return batch;
}

TextEncoding DefaultTextEncoder::encode(const std::vector<std::string>& prompts) const {
    torch::NoGradGuard noGrad;
    auto batch = prepare(prompts);
    DefaultTextModel model = model_;  // shares the module; forward is not const
    // A loaded model is already in eval mode and shared by concurrent jobs: only a model being
    // trained is switched (and switched back), so inference never writes to shared state.
    const bool wasTraining = model->is_training();
    if (wasTraining) model->eval();
    const auto device = model->parameters().front().device();
    batch.mask = batch.mask.to(device);
    const auto out = model->forward(batch.ids.to(device), batch.mask);
    if (wasTraining) model->train();
    return {out.sentence, out.words, batch.mask, std::move(batch.unknownWords)};
}

}  // namespace come::text
