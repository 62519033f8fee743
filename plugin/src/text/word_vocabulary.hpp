#pragma once
// The word vocabulary of the embedded default text encoder, built from the project's captions.
// Words are normalised so that the surface forms of one word share an id: lowercase, punctuation
// split off, contractions expanded ("doesn't" -> does not), common irregular forms mapped
// ("ran" -> run) and regular inflections stemmed (walks / walking / walked -> walk, hands -> hand;
// Porter's steps 1a, 1b and 5). Words outside the vocabulary are never dropped silently: they
// map to <unk> and are reported.
#include <cstdint>
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace come::text {

class WordVocabulary {
  public:
    static constexpr int32_t kPad = 0;  // padding (masked out)
    static constexpr int32_t kUnk = 1;  // a word outside the vocabulary
    static constexpr int32_t kBos = 2;  // starts every sequence (sentence summary position)
    static constexpr int32_t kNumSpecial = 3;
    static constexpr size_t kMaxSize = 200000;
    static constexpr size_t kMaxWordBytes = 64;
    static constexpr size_t kMaxTextBytes = 16384;

    // The words of a text in order, lowercased and split at anything that is not a letter or a
    // digit, contractions expanded. Throws for invalid UTF-8 or text over kMaxTextBytes.
    static std::vector<std::string> splitWords(std::string_view text);
    // The vocabulary key of one word from splitWords (irregular forms, then stemming).
    static std::string normalizeWord(std::string_view word);

    // Counts the keys of all captions and keeps those seen at least `minCount` times, the most
    // frequent first (ties alphabetically), at most `maxWords` of them.
    static WordVocabulary build(const std::vector<std::string>& captions, int64_t minCount = 1,
                                size_t maxWords = 50000);
    // A vocabulary holding exactly these keys (after the specials), in this order. Keys must be
    // normalised (normalizeWord(k) == k), unique, non-empty.
    static WordVocabulary fromKeys(const std::vector<std::string>& keys,
                                   const std::string& nameForErrors = "word vocabulary");

    struct Encoded {
        std::vector<int32_t> ids;          // one per word (no <bos>), kUnk for unknown words
        std::vector<std::string> words;    // the words as split (lowercase surface forms)
        std::vector<std::string> unknown;  // the words that mapped to kUnk, in order
    };
    Encoded encode(std::string_view text) const;

    int32_t size() const { return int32_t(tokens_.size()); }
    // The id of a key, or kUnk.
    int32_t idOf(std::string_view key) const;
    const std::string& token(int32_t id) const;
    const std::vector<std::string>& tokens() const { return tokens_; }

    nlohmann::json toJson() const;
    static WordVocabulary fromJson(const nlohmann::json& json, const std::string& nameForErrors);
    void save(const std::filesystem::path& path) const;  // atomic
    static WordVocabulary load(const std::filesystem::path& path);

  private:
    std::vector<std::string> tokens_;
    std::vector<int64_t> counts_;  // caption counts per token (0 for specials / fromKeys)
    std::unordered_map<std::string, int32_t> index_;
};

}  // namespace come::text
