#include "text/bert_tokenizer.hpp"

#include <stdexcept>

#include "come/skeleton/atomic_file.hpp"
#include "io/utf8.hpp"
#include "text/bert_unicode.hpp"

namespace come::text {

namespace {

constexpr std::string_view kBertSpecialTokens[] = {"[PAD]", "[UNK]", "[CLS]", "[SEP]", "[MASK]"};
constexpr std::string_view kBertContinuation = "##";

// BertNormalizer on text without special tokens, as code points.
std::u32string bertNormalize(std::u32string_view text) {
    std::u32string cleaned;
    cleaned.reserve(text.size());
    for (char32_t c : text) {
        if (bert_unicode::isControl(c)) continue;
        if (bert_unicode::isCleanSpace(c)) {
            cleaned.push_back(U' ');
        } else if (bert_unicode::isCjkIdeograph(c)) {
            cleaned.push_back(U' ');
            cleaned.push_back(c);
            cleaned.push_back(U' ');
        } else {
            cleaned.push_back(c);
        }
    }
    return bert_unicode::lowercase(bert_unicode::stripAccents(cleaned));
}

// BertPreTokenizer: split at whitespace (dropped) and around each punctuation character.
void bertSplitWords(std::u32string_view text, std::vector<std::string>& out) {
    size_t start = 0;
    auto flush = [&](size_t end) {
        if (end > start) out.push_back(io::encodeUtf8(text.substr(start, end - start)));
    };
    for (size_t i = 0; i < text.size(); ++i) {
        if (bert_unicode::isSplitSpace(text[i])) {
            flush(i);
            start = i + 1;
        } else if (bert_unicode::isPunctuation(text[i])) {
            flush(i);
            out.push_back(io::encodeUtf8(text.substr(i, 1)));
            start = i + 1;
        }
    }
    flush(text.size());
}

bool isBertSpecialToken(std::string_view word) {
    for (auto s : kBertSpecialTokens)
        if (word == s) return true;
    return false;
}

}  // namespace

BertTokenizer BertTokenizer::fromFile(const std::filesystem::path& path) {
    return fromVocabText(come::readFileLimited(path, kMaxVocabBytes), path.string());
}

BertTokenizer BertTokenizer::fromVocabText(std::string_view text, const std::string& name) {
    if (text.size() > kMaxVocabBytes)
        throw std::runtime_error(name + ": vocabulary of " + std::to_string(text.size()) +
                                 " bytes exceeds the limit of " + std::to_string(kMaxVocabBytes));
    BertTokenizer tok;
    size_t pos = 0;
    while (pos < text.size()) {
        size_t end = text.find('\n', pos);
        if (end == std::string_view::npos) end = text.size();
        const std::string_view line = text.substr(pos, end - pos);
        const std::string where = name + ": line " + std::to_string(tok.vocab_.size() + 1);
        if (line.empty()) throw std::runtime_error(where + ": empty token");
        if (!io::isValidUtf8(line)) throw std::runtime_error(where + ": not valid UTF-8");
        if (tok.vocab_.size() >= kMaxVocabTokens)
            throw std::runtime_error(name + ": more than " + std::to_string(kMaxVocabTokens) +
                                     " tokens");
        tok.vocab_.emplace_back(line);
        pos = end + 1;
    }
    for (size_t i = 0; i < tok.vocab_.size(); ++i) tok.ids_[tok.vocab_[i]] = int32_t(i);
    int32_t* specialIds[] = {&tok.pad_, &tok.unk_, &tok.cls_, &tok.sep_, &tok.mask_};
    for (size_t k = 0; k < std::size(kBertSpecialTokens); ++k) {
        const auto it = tok.ids_.find(std::string(kBertSpecialTokens[k]));
        if (it == tok.ids_.end())
            throw std::runtime_error(name + ": vocabulary has no " +
                                     std::string(kBertSpecialTokens[k]) + " token");
        *specialIds[k] = it->second;
    }
    return tok;
}

const std::string& BertTokenizer::tokenString(int32_t id) const {
    if (id < 0 || size_t(id) >= vocab_.size())
        throw std::runtime_error("BERT tokenizer: token id " + std::to_string(id) +
                                 " outside the vocabulary of " + std::to_string(vocab_.size()));
    return vocab_[size_t(id)];
}

std::vector<std::string> BertTokenizer::words(std::string_view text) const {
    if (text.size() > kMaxPromptBytes)
        throw std::runtime_error("BERT tokenizer: prompt of " + std::to_string(text.size()) +
                                 " bytes exceeds the limit of " + std::to_string(kMaxPromptBytes));
    if (!io::isValidUtf8(text))
        throw std::runtime_error("BERT tokenizer: prompt is not valid UTF-8");
    std::vector<std::string> out;
    // Special tokens match the raw text, leftmost first (none is a prefix of another).
    size_t start = 0;
    auto addSegment = [&](size_t end) {
        if (end > start)
            bertSplitWords(bertNormalize(io::decodeUtf8(text.substr(start, end - start))), out);
    };
    for (size_t i = 0; i < text.size(); ++i) {
        if (text[i] != '[') continue;
        for (auto s : kBertSpecialTokens) {
            if (text.compare(i, s.size(), s) != 0) continue;
            addSegment(i);
            out.emplace_back(s);
            start = i + s.size();
            i = start - 1;
            break;
        }
    }
    addSegment(text.size());
    return out;
}

void BertTokenizer::wordPiece(std::string_view word, std::vector<int32_t>& out,
                              std::vector<std::string>* unknownWords) const {
    const std::u32string chars = io::decodeUtf8(word, "BERT tokenizer: word");
    const size_t before = out.size();
    bool unknown = chars.size() > kMaxInputCharsPerWord;
    std::string piece;
    for (size_t start = 0; !unknown && start < chars.size();) {
        int32_t found = -1;
        size_t end = chars.size();
        for (; end > start; --end) {
            piece.assign(start > 0 ? kBertContinuation : std::string_view());
            piece += io::encodeUtf8(std::u32string_view(chars).substr(start, end - start));
            const auto it = ids_.find(piece);
            if (it != ids_.end()) {
                found = it->second;
                break;
            }
        }
        if (found < 0) {
            unknown = true;
            break;
        }
        out.push_back(found);
        start = end;
    }
    if (unknown) {
        out.resize(before);
        out.push_back(unk_);
        if (unknownWords) unknownWords->emplace_back(word);
    }
}

std::vector<int32_t> BertTokenizer::encode(std::string_view text,
                                           std::vector<std::string>* unknownWords) const {
    std::vector<int32_t> ids;
    for (const auto& word : words(text)) {
        if (isBertSpecialToken(word))
            ids.push_back(ids_.at(word));
        else
            wordPiece(word, ids, unknownWords);
    }
    return ids;
}

std::vector<int32_t> BertTokenizer::tokenize(std::string_view text, size_t maxLength,
                                             std::vector<std::string>* unknownWords) const {
    if (maxLength < 2 || maxLength > (size_t(1) << 16))
        throw std::runtime_error("BERT tokenizer: invalid maximum length " +
                                 std::to_string(maxLength));
    std::vector<int32_t> ids{cls_};
    const auto pieces = encode(text, unknownWords);
    const size_t keep = std::min(pieces.size(), maxLength - 2);
    ids.insert(ids.end(), pieces.begin(), pieces.begin() + std::ptrdiff_t(keep));
    ids.push_back(sep_);
    return ids;
}

}  // namespace come::text
