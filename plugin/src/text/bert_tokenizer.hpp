#pragma once
// BERT's uncased WordPiece tokenizer as the Hugging Face `tokenizers` library runs it for
// all-MiniLM-L6-v2 (tokenizer.json: BertNormalizer, BertPreTokenizer, WordPiece, [CLS]/[SEP]):
//   1. the special tokens ([PAD] [UNK] [CLS] [SEP] [MASK]) written in the raw text are kept whole;
//   2. the rest is cleaned (NUL, U+FFFD and control/format/unassigned/private-use characters
//      dropped, whitespace becomes a space), CJK ideographs are padded with spaces, accents are
//      stripped (NFD, then category Mn dropped) and every character is lowercased on its own;
//   3. words are split at whitespace, and every punctuation character becomes a word of its own;
//   4. each word is split greedily into the longest vocabulary pieces from the left ("##" marks a
//      continuation); a word over 100 characters, or one with a part no piece matches, becomes
//      [UNK] as a whole.
// No LibTorch: fuzzable on its own.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace come::text {

class BertTokenizer {
  public:
    // Prompts longer than this are refused (as the CLIP tokenizer does): bounds all work.
    static constexpr size_t kMaxPromptBytes = 16384;
    static constexpr size_t kMaxInputCharsPerWord = 100;
    static constexpr size_t kMaxVocabBytes = size_t(16) << 20;
    static constexpr size_t kMaxVocabTokens = size_t(1) << 20;

    // vocab.txt: one token per line, id = line number from 0 (a repeated token keeps its last
    // line, as Hugging Face's load_vocab). Must hold [PAD], [UNK], [CLS], [SEP] and [MASK].
    static BertTokenizer fromFile(const std::filesystem::path& vocabFile);
    static BertTokenizer fromVocabText(std::string_view text, const std::string& nameForErrors);

    int32_t vocabSize() const { return int32_t(vocab_.size()); }
    int32_t padId() const { return pad_; }
    int32_t unkId() const { return unk_; }
    int32_t clsId() const { return cls_; }
    int32_t sepId() const { return sep_; }
    const std::string& tokenString(int32_t id) const;

    // Steps 1-3: the words (UTF-8) in order; special tokens appear as themselves. Throws for
    // invalid UTF-8 or text over kMaxPromptBytes.
    std::vector<std::string> words(std::string_view text) const;
    // Steps 1-4 without [CLS]/[SEP], never truncated. `unknownWords`, when given, receives the
    // words (as step 3 left them) that became [UNK].
    std::vector<int32_t> encode(std::string_view text,
                                std::vector<std::string>* unknownWords = nullptr) const;
    // [CLS] + encode(text) + [SEP]; longer than maxLength (>= 2): the first maxLength - 2 pieces
    // are kept, as the reference truncates. Not padded.
    std::vector<int32_t> tokenize(std::string_view text, size_t maxLength,
                                  std::vector<std::string>* unknownWords = nullptr) const;

  private:
    BertTokenizer() = default;
    void wordPiece(std::string_view word, std::vector<int32_t>& out,
                   std::vector<std::string>* unknownWords) const;

    std::vector<std::string> vocab_;
    std::unordered_map<std::string, int32_t> ids_;
    int32_t pad_ = 0, unk_ = 0, cls_ = 0, sep_ = 0, mask_ = 0;
};

}  // namespace come::text
