#include "text/clip_tokenizer.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

#include "come/skeleton/atomic_file.hpp"
#include "io/gzip.hpp"
#include "io/utf8.hpp"
#include "text/html_unescape.hpp"
#include "text/unicode_tables.hpp"

namespace come::text {

namespace {

constexpr std::string_view kSot = "<|startoftext|>";
constexpr std::string_view kEot = "<|endoftext|>";
constexpr size_t kMaxVocabFileBytes = size_t(64) << 20;

uint64_t pairKey(int32_t a, int32_t b) {
    return (uint64_t(uint32_t(a)) << 32) | uint32_t(b);
}

// Python str.strip() (its isspace set).
std::u32string_view stripPython(std::u32string_view s) {
    size_t b = 0, e = s.size();
    while (b < e && unicode::isPythonSpace(s[b])) ++b;
    while (e > b && unicode::isPythonSpace(s[e - 1])) --e;
    return s.substr(b, e - b);
}

// Length of a literal (lowercase ASCII, regex IGNORECASE) at s[i], or 0.
size_t matchLiteral(std::u32string_view s, size_t i, std::string_view literal) {
    if (s.size() - i < literal.size()) return 0;
    for (size_t k = 0; k < literal.size(); ++k)
        if (!unicode::matchesIgnoreCase(char32_t(uint8_t(literal[k])), s[i + k])) return 0;
    return literal.size();
}

}  // namespace

std::vector<char32_t> clipBytesToUnicode() {
    std::vector<char32_t> table(256, 0);
    std::vector<bool> printable(256, false);
    for (int b = '!'; b <= '~'; ++b) printable[size_t(b)] = true;
    for (int b = 0xa1; b <= 0xac; ++b) printable[size_t(b)] = true;
    for (int b = 0xae; b <= 0xff; ++b) printable[size_t(b)] = true;
    char32_t next = 256;
    for (int b = 0; b < 256; ++b) table[size_t(b)] = printable[size_t(b)] ? char32_t(b) : next++;
    return table;
}

ClipTokenizer ClipTokenizer::fromFile(const std::filesystem::path& path, int numMerges) {
    const std::string raw = come::readFileLimited(path, kMaxVocabFileBytes);
    const bool gz = raw.size() >= 2 && uint8_t(raw[0]) == 0x1f && uint8_t(raw[1]) == 0x8b;
    const std::string text = gz ? io::gunzip(raw, path.string(), kMaxVocabFileBytes) : raw;
    return fromMergesText(text, path.string(), numMerges);
}

ClipTokenizer ClipTokenizer::fromMergesText(std::string_view text, const std::string& name,
                                            int numMerges) {
    if (numMerges < 0 || numMerges > 1000000)
        throw std::runtime_error(name + ": invalid merge count " + std::to_string(numMerges));
    if (!io::isValidUtf8(text)) throw std::runtime_error(name + ": merges file is not valid UTF-8");
    ClipTokenizer tok;

    // Ids follow simple_tokenizer.py: byte characters in bytes_to_unicode order (printable
    // first), the same with </w>, merges in rank order, then the two special tokens.
    const auto byteChars = clipBytesToUnicode();
    std::vector<int> order;
    for (int b = 0; b < 256; ++b)
        if (byteChars[size_t(b)] < 256) order.push_back(b);
    for (int b = 0; b < 256; ++b)
        if (byteChars[size_t(b)] >= 256) order.push_back(b);
    for (int b : order) {
        std::string s;
        io::appendUtf8(s, byteChars[size_t(b)]);
        tok.byteToId_[b] = int32_t(tok.vocab_.size());
        tok.charToByte_[byteChars[size_t(b)]] = uint8_t(b);
        tok.vocab_.push_back(s);
    }
    for (size_t i = 0; i < 256; ++i) tok.vocab_.push_back(tok.vocab_[i] + "</w>");

    // Line 1 is a version header; lines 2 .. numMerges+1 are "left right" pairs.
    std::vector<std::pair<std::string, std::string>> pairs;
    pairs.reserve(size_t(numMerges));
    size_t pos = 0;
    int lineNo = 0;
    while (int(pairs.size()) < numMerges) {
        if (pos > text.size())
            throw std::runtime_error(name + ": has only " + std::to_string(pairs.size()) +
                                     " merge lines, " + std::to_string(numMerges) + " needed");
        size_t end = text.find('\n', pos);
        if (end == std::string_view::npos) end = text.size();
        const std::string_view line = text.substr(pos, end - pos);
        pos = end + 1;
        if (++lineNo == 1) continue;
        std::vector<std::string> parts;
        size_t k = 0;
        while (k < line.size()) {
            while (k < line.size() && (line[k] == ' ' || line[k] == '\t' || line[k] == '\r')) ++k;
            size_t s = k;
            while (k < line.size() && line[k] != ' ' && line[k] != '\t' && line[k] != '\r') ++k;
            if (k > s) parts.emplace_back(line.substr(s, k - s));
        }
        if (parts.size() != 2)
            throw std::runtime_error(name + ": line " + std::to_string(lineNo) +
                                     ": expected two symbols, found " +
                                     std::to_string(parts.size()));
        pairs.emplace_back(std::move(parts[0]), std::move(parts[1]));
    }
    for (const auto& [a, b] : pairs) tok.vocab_.push_back(a + b);
    tok.vocab_.emplace_back(kSot);
    tok.vocab_.emplace_back(kEot);
    // dict(zip(vocab, ids)): a repeated string keeps its last id, as in Python.
    for (size_t i = 0; i < tok.vocab_.size(); ++i) tok.encoder_[tok.vocab_[i]] = int32_t(i);
    tok.sot_ = tok.encoder_.at(std::string(kSot));
    tok.eot_ = tok.encoder_.at(std::string(kEot));
    // bpe_ranks = dict(zip(merges, ranks)): a repeated pair keeps its last rank. A pair whose
    // halves are not tokens can never occur in a word, so it is left out.
    for (size_t rank = 0; rank < pairs.size(); ++rank) {
        const auto& [a, b] = pairs[rank];
        const auto ia = tok.encoder_.find(a), ib = tok.encoder_.find(b);
        if (ia == tok.encoder_.end() || ib == tok.encoder_.end()) continue;
        tok.merges_[pairKey(ia->second, ib->second)] = {int32_t(rank), tok.encoder_.at(a + b)};
    }
    return tok;
}

const std::string& ClipTokenizer::tokenString(int32_t id) const {
    if (id < 0 || size_t(id) >= vocab_.size())
        throw std::runtime_error("CLIP tokenizer: token id " + std::to_string(id) +
                                 " outside the vocabulary of " + std::to_string(vocab_.size()));
    return vocab_[size_t(id)];
}

std::string ClipTokenizer::cleanText(std::string_view text) const {
    if (text.size() > kMaxPromptBytes)
        throw std::runtime_error("CLIP tokenizer: prompt of " + std::to_string(text.size()) +
                                 " bytes exceeds the limit of " + std::to_string(kMaxPromptBytes));
    std::u32string s = io::decodeUtf8(text, "CLIP tokenizer: prompt");
    s = pythonHtmlUnescape(pythonHtmlUnescape(s));
    const auto stripped = stripPython(s);
    std::u32string collapsed;
    collapsed.reserve(stripped.size());
    for (size_t i = 0; i < stripped.size();) {
        if (unicode::isRegexSpace(stripped[i])) {
            while (i < stripped.size() && unicode::isRegexSpace(stripped[i])) ++i;
            collapsed.push_back(U' ');
        } else {
            collapsed.push_back(stripped[i++]);
        }
    }
    return io::encodeUtf8(unicode::pythonLower(stripPython(collapsed)));
}

std::vector<std::string> ClipTokenizer::preTokenize(std::string_view cleaned) const {
    // <\|startoftext\|>|<\|endoftext\|>|'s|'t|'re|'ve|'m|'ll|'d|[\p{L}]+|[\p{N}]|[^\s\p{L}\p{N}]+
    // (IGNORECASE), alternatives tried in order at each position, as regex.findall does.
    static constexpr std::string_view kContractions[] = {"'s", "'t",  "'re", "'ve",
                                                         "'m", "'ll", "'d"};
    const std::u32string s = io::decodeUtf8(cleaned, "CLIP tokenizer: cleaned text");
    std::vector<std::string> pieces;
    size_t i = 0;
    while (i < s.size()) {
        size_t len = matchLiteral(s, i, kSot);
        if (!len) len = matchLiteral(s, i, kEot);
        for (size_t c = 0; !len && c < std::size(kContractions); ++c)
            len = matchLiteral(s, i, kContractions[c]);
        if (!len && unicode::isLetter(s[i])) {
            len = 1;
            while (i + len < s.size() && unicode::isLetter(s[i + len])) ++len;
        }
        if (!len && unicode::isNumber(s[i])) len = 1;
        auto isOther = [](char32_t c) {
            return !unicode::isRegexSpace(c) && !unicode::isLetter(c) && !unicode::isNumber(c);
        };
        if (!len && isOther(s[i])) {
            len = 1;
            while (i + len < s.size() && isOther(s[i + len])) ++len;
        }
        if (!len) {  // whitespace: no alternative matches, findall moves on
            ++i;
            continue;
        }
        pieces.push_back(io::encodeUtf8(std::u32string_view(s).substr(i, len)));
        i += len;
    }
    return pieces;
}

void ClipTokenizer::bpe(std::string_view piece, std::vector<int32_t>& out) const {
    // The special-token strings are pre-seeded in SimpleTokenizer's cache and map to themselves.
    if (piece == kSot || piece == kEot) {
        out.push_back(encoder_.at(std::string(piece)));
        return;
    }
    std::vector<int32_t> word;
    word.reserve(piece.size());
    for (char c : piece) word.push_back(byteToId_[uint8_t(c)]);
    word.back() += 256;  // the last symbol carries </w>
    std::vector<int32_t> next;
    while (word.size() > 1) {
        // The adjacent pair with the lowest rank; every non-overlapping occurrence is merged.
        int32_t bestRank = std::numeric_limits<int32_t>::max(), merged = -1;
        int32_t first = -1, second = -1;
        for (size_t k = 0; k + 1 < word.size(); ++k) {
            const auto it = merges_.find(pairKey(word[k], word[k + 1]));
            if (it != merges_.end() && it->second.first < bestRank) {
                bestRank = it->second.first;
                merged = it->second.second;
                first = word[k];
                second = word[k + 1];
            }
        }
        if (merged < 0) break;
        next.clear();
        for (size_t k = 0; k < word.size();) {
            if (k + 1 < word.size() && word[k] == first && word[k + 1] == second) {
                next.push_back(merged);
                k += 2;
            } else {
                next.push_back(word[k++]);
            }
        }
        word.swap(next);
    }
    out.insert(out.end(), word.begin(), word.end());
}

std::vector<int32_t> ClipTokenizer::encode(std::string_view text) const {
    std::vector<int32_t> ids;
    for (const auto& piece : preTokenize(cleanText(text))) {
        // Each UTF-8 byte becomes one byte character; BPE works on those characters' ids.
        bpe(piece, ids);
    }
    return ids;
}

std::vector<int32_t> ClipTokenizer::tokenize(std::string_view text, int contextLength,
                                             bool truncate) const {
    if (contextLength < 2 || contextLength > 1 << 16)
        throw std::runtime_error("CLIP tokenizer: invalid context length " +
                                 std::to_string(contextLength));
    std::vector<int32_t> tokens{sot_};
    const auto ids = encode(text);
    tokens.insert(tokens.end(), ids.begin(), ids.end());
    tokens.push_back(eot_);
    if (tokens.size() > size_t(contextLength)) {
        if (!truncate)
            throw std::runtime_error("CLIP tokenizer: input is too long for context length " +
                                     std::to_string(contextLength) + " (" +
                                     std::to_string(tokens.size()) + " tokens)");
        tokens.resize(size_t(contextLength));
        tokens.back() = eot_;
    }
    tokens.resize(size_t(contextLength), 0);
    return tokens;
}

std::string ClipTokenizer::decode(const std::vector<int32_t>& ids) const {
    std::string bytes;
    for (int32_t id : ids) {
        const auto chars = io::decodeUtf8(tokenString(id), "CLIP vocabulary");
        for (char32_t c : chars) {
            const auto it = charToByte_.find(c);
            if (it == charToByte_.end())
                throw std::runtime_error("CLIP tokenizer: token " + std::to_string(id) +
                                         " holds a character outside the byte alphabet");
            bytes.push_back(char(it->second));
        }
    }
    std::string text = io::encodeUtf8(io::decodeUtf8Replacing(bytes));
    for (size_t p = text.find("</w>"); p != std::string::npos; p = text.find("</w>", p))
        text.replace(p, 4, " "), p += 1;
    return text;
}

}  // namespace come::text
