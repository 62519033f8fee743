#pragma once
// The evaluator's own caption tokenisation, independent of the generator's text encoders (an
// evaluator sharing the generator's text path would reward its quirks). As T2M, a caption is
// its tagged tokens "word/POS": each token becomes a word id and a part-of-speech id. Captions
// without tags fall back to their text split at non-alphanumerics (POS "X").
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "come/skeleton/dataset.hpp"

namespace come::eval {

class CaptionVocabulary {
  public:
    static constexpr int32_t kPad = 0, kUnk = 1, kSos = 2, kEos = 3, kNumSpecial = 4;
    static constexpr size_t kMaxWords = 100000;
    static constexpr int kMaxTokens = 20;  // T2M's max_text_len; longer captions are cut

    struct Encoded {
        std::vector<int32_t> words, pos;  // <sos> w1 .. wn <eos>, same length
    };

    // Every word and tag of the texts (words seen fewer than minCount times stay <unk>).
    static CaptionVocabulary build(const std::vector<const DatasetText*>& texts,
                                   int64_t minCount = 1);
    Encoded encode(const DatasetText& text) const;

    int32_t wordCount() const { return static_cast<int32_t>(words_.size()); }
    int32_t posCount() const { return static_cast<int32_t>(pos_.size()); }

    nlohmann::json toJson() const;
    // Strict: errors name `source` and the field.
    static CaptionVocabulary fromJson(const nlohmann::json& j, const std::string& source);

  private:
    static std::vector<std::pair<std::string, std::string>> splitTokens(const DatasetText& text);
    std::vector<std::string> words_, pos_;  // index = id
    std::map<std::string, int32_t> wordIds_, posIds_;
};

}  // namespace come::eval
