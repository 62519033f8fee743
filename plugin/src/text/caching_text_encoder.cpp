#include "text/caching_text_encoder.hpp"

#include <algorithm>
#include <stdexcept>

namespace come::text {

CachingTextEncoder::CachingTextEncoder(std::shared_ptr<const TextEncoder> inner, size_t maxBytes)
    : inner_(std::move(inner)), maxBytes_(maxBytes) {
    if (!inner_) throw std::invalid_argument("CachingTextEncoder: no encoder");
}

size_t CachingTextEncoder::cachedPrompts() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return cache_.size();
}

TextEncoding CachingTextEncoder::encode(const std::vector<std::string>& prompts) const {
    if (prompts.empty() || prompts.size() > kMaxPromptsPerBatch)
        throw std::runtime_error("text encoder: batch of " + std::to_string(prompts.size()) +
                                 " prompts (1.." + std::to_string(kMaxPromptsPerBatch) +
                                 " allowed)");
    std::lock_guard<std::mutex> lock(mutex_);
    // The prompts not yet known, each once.
    std::vector<std::string> missing;
    for (const auto& p : prompts)
        if (!cache_.count(p) && std::find(missing.begin(), missing.end(), p) == missing.end())
            missing.push_back(p);
    std::map<std::string, Entry> fresh;
    for (const auto& prompt : missing) {
        // Alone, so a cached encoding is a function of its prompt only, whatever batch first
        // asked for it (resumed training draws the same numbers as an uninterrupted run).
        const TextEncoding e = inner_->encode({prompt});
        const int64_t length = e.wordMask[0].sum().item<int64_t>();
        Entry entry{e.sentence[0].to(torch::kCPU).clone(),
                    e.words[0].narrow(0, 0, length).to(torch::kCPU).clone(), e.unknownWords[0]};
        const size_t bytes = size_t(entry.sentence.numel() + entry.words.numel()) * sizeof(float);
        if (bytes_ + bytes <= maxBytes_) {
            bytes_ += bytes;
            cache_.emplace(prompt, std::move(entry));
        } else {
            fresh.emplace(prompt, std::move(entry));
        }
    }
    const auto entryOf = [&](const std::string& p) -> const Entry& {
        auto it = cache_.find(p);
        return it != cache_.end() ? it->second : fresh.at(p);
    };
    int64_t longest = 1;
    for (const auto& p : prompts) longest = std::max(longest, entryOf(p).words.size(0));
    const auto b = static_cast<int64_t>(prompts.size());
    TextEncoding out;
    out.sentence = torch::empty({b, sentenceDim()});
    out.words = torch::zeros({b, longest, wordDim()});
    out.wordMask = torch::zeros({b, longest}, torch::kBool);
    for (int64_t i = 0; i < b; ++i) {
        const Entry& e = entryOf(prompts[size_t(i)]);
        out.sentence[i].copy_(e.sentence);
        const int64_t length = e.words.size(0);
        out.words[i].narrow(0, 0, length).copy_(e.words);
        out.wordMask[i].narrow(0, 0, length).fill_(true);
        out.unknownWords.push_back(e.unknownWords);
    }
    return out;
}

}  // namespace come::text
