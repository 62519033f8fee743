#include "text/hybrid_text_encoder.hpp"

#include <stdexcept>
#include <utility>

namespace come::text {

HybridTextEncoder::HybridTextEncoder(std::shared_ptr<const TextEncoder> words,
                                     std::shared_ptr<const TextEncoder> sentence)
    : words_(std::move(words)), sentence_(std::move(sentence)) {
    if (!words_ || !sentence_) throw std::invalid_argument("hybrid text encoder: null encoder");
}

int64_t HybridTextEncoder::sentenceDim() const {
    return words_->sentenceDim() + sentence_->sentenceDim();
}

int64_t HybridTextEncoder::wordDim() const {
    return words_->wordDim() + sentence_->wordDim();
}

int64_t HybridTextEncoder::maxWords() const {
    return words_->maxWords() + sentence_->maxWords();
}

TextEncoding HybridTextEncoder::encode(const std::vector<std::string>& prompts) const {
    const TextEncoding a = words_->encode(prompts);
    const TextEncoding b = sentence_->encode(prompts);
    const auto cpu = [](const torch::Tensor& t) { return t.to(torch::kCPU, torch::kFloat); };
    const auto aWords = cpu(a.words), bWords = cpu(b.words);
    const auto aMask = a.wordMask.to(torch::kCPU), bMask = b.wordMask.to(torch::kCPU);
    const int64_t n = int64_t(prompts.size());
    const int64_t da = aWords.size(2), db = bWords.size(2);
    const auto aLen = aMask.sum(1), bLen = bMask.sum(1);
    const int64_t longest = (aLen + bLen).max().item<int64_t>();

    TextEncoding out;
    out.words = torch::zeros({n, longest, da + db});
    out.wordMask = torch::zeros({n, longest}, torch::kBool);
    for (int64_t i = 0; i < n; ++i) {
        // Real tokens are a prefix of each row in both encoders (padding only after them).
        const int64_t la = aLen[i].item<int64_t>(), lb = bLen[i].item<int64_t>();
        out.words[i].narrow(0, 0, la).narrow(1, 0, da).copy_(aWords[i].narrow(0, 0, la));
        out.words[i].narrow(0, la, lb).narrow(1, da, db).copy_(bWords[i].narrow(0, 0, lb));
        out.wordMask[i].narrow(0, 0, la + lb).fill_(true);
    }
    out.sentence = torch::cat({cpu(a.sentence), cpu(b.sentence)}, 1);
    out.unknownWords = b.unknownWords;
    return out;
}

}  // namespace come::text
