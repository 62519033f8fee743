#pragma once
// CLIP's byte-level BPE tokenizer (openai/CLIP simple_tokenizer.py and clip.tokenize), reproduced
// exactly: cleaning (html.unescape twice, whitespace collapsing, Python lowercasing), the
// pre-tokenising regex, bytes_to_unicode, rank-ordered BPE over the first 48,894 merges, and
// SOT/EOT framing with truncation to the context length. ftfy.fix_text is not applied (see
// docs in README: identical for clean text).
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace come::text {

class ClipTokenizer {
  public:
    static constexpr int kDefaultMerges = 48894;  // 49152 - 256 - 2
    static constexpr size_t kMaxPromptBytes = 16384;

    // Loads the merges file (bpe_simple_vocab_16e6.txt.gz, gzip or plain text). Vocabulary:
    // 256 byte characters, the same with "</w>", one token per merge, <|startoftext|>,
    // <|endoftext|>.
    static ClipTokenizer fromFile(const std::filesystem::path& mergesFile,
                                  int numMerges = kDefaultMerges);
    // The same from the decompressed text.
    static ClipTokenizer fromMergesText(std::string_view text, const std::string& nameForErrors,
                                        int numMerges = kDefaultMerges);

    int32_t vocabSize() const { return int32_t(vocab_.size()); }
    int32_t sotToken() const { return sot_; }
    int32_t eotToken() const { return eot_; }
    // The vocabulary string of an id (byte-mapped characters as UTF-8, "</w>" suffix).
    const std::string& tokenString(int32_t id) const;

    // whitespace_clean(basic_clean(text)).lower() without ftfy, as UTF-8. Throws for invalid
    // UTF-8 or text over kMaxPromptBytes.
    std::string cleanText(std::string_view text) const;
    // The regex pieces of already cleaned text.
    std::vector<std::string> preTokenize(std::string_view cleaned) const;
    // SimpleTokenizer.encode: BPE ids without SOT/EOT, never truncated.
    std::vector<int32_t> encode(std::string_view text) const;
    // clip.tokenize for one text: SOT + ids + EOT, zero-padded to `contextLength`. Too long: with
    // `truncate` the first contextLength ids are kept and the last becomes EOT, else it throws.
    std::vector<int32_t> tokenize(std::string_view text, int contextLength = 77,
                                  bool truncate = true) const;
    // SimpleTokenizer.decode: ids back to text ("</w>" becomes a space, invalid UTF-8 U+FFFD).
    std::string decode(const std::vector<int32_t>& ids) const;

  private:
    ClipTokenizer() = default;
    void bpe(std::string_view pieceBytes, std::vector<int32_t>& out) const;

    std::vector<std::string> vocab_;
    std::unordered_map<std::string, int32_t> encoder_;
    // (left id << 32 | right id) -> rank and merged id.
    std::unordered_map<uint64_t, std::pair<int32_t, int32_t>> merges_;
    int32_t byteToId_[256] = {};
    std::unordered_map<char32_t, uint8_t> charToByte_;
    int32_t sot_ = 0, eot_ = 0;
};

// bytes_to_unicode(): the printable bytes map to themselves, the other 68 to U+0100 upwards.
// Element i is the code point of byte i.
std::vector<char32_t> clipBytesToUnicode();

}  // namespace come::text
