#include "text/word_vocabulary.hpp"

#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "come/skeleton/atomic_file.hpp"
#include "io/utf8.hpp"
#include "text/unicode_tables.hpp"

namespace come::text {

namespace {

const char* const kSpecialTokens[] = {"<pad>", "<unk>", "<bos>"};
constexpr std::string_view kFormat = "come-word-vocabulary";
constexpr size_t kMaxFileBytes = size_t(32) << 20;

// Irregular forms frequent in motion captions, mapped to the form the stemmer then reduces.
const std::unordered_map<std::string, std::string>& irregularForms() {
    static const std::unordered_map<std::string, std::string> table = {
        {"ran", "run"},       {"went", "go"},        {"gone", "go"},       {"goes", "go"},
        {"does", "do"},       {"did", "do"},         {"done", "do"},       {"sat", "sit"},
        {"stood", "stand"},   {"threw", "throw"},    {"thrown", "throw"},  {"fell", "fall"},
        {"fallen", "fall"},   {"got", "get"},        {"took", "take"},     {"taken", "take"},
        {"came", "come"},     {"began", "begin"},    {"begun", "begin"},   {"swam", "swim"},
        {"swum", "swim"},     {"spun", "spin"},      {"knelt", "kneel"},   {"leapt", "leap"},
        {"crept", "creep"},   {"swung", "swing"},    {"hung", "hang"},     {"held", "hold"},
        {"rose", "rise"},     {"risen", "rise"},     {"drew", "draw"},     {"drawn", "draw"},
        {"struck", "strike"}, {"caught", "catch"},   {"brought", "bring"}, {"kept", "keep"},
        {"slid", "slide"},    {"shook", "shake"},    {"shaken", "shake"},  {"bent", "bend"},
        {"flew", "fly"},      {"flies", "fly"},      {"feet", "foot"},     {"men", "man"},
        {"women", "woman"},   {"children", "child"}, {"is", "be"},         {"are", "be"},
        {"was", "be"},        {"were", "be"},        {"been", "be"},       {"being", "be"},
        {"am", "be"},         {"has", "have"},       {"had", "have"},      {"having", "have"},
        {"its", "it"},        {"this", "this"},      {"his", "his"},       {"as", "as"},
    };
    return table;
}

bool isAsciiLower(const std::string& w) {
    return std::all_of(w.begin(), w.end(), [](char c) { return c >= 'a' && c <= 'z'; });
}

// Porter's consonant test (y is a consonant at the start or after a vowel).
bool isConsonant(const std::string& w, size_t i) {
    switch (w[i]) {
        case 'a':
        case 'e':
        case 'i':
        case 'o':
        case 'u':
            return false;
        case 'y':
            return i == 0 || !isConsonant(w, i - 1);
        default:
            return true;
    }
}

// Porter's measure m of w[0..n): the number of vowel-consonant sequences.
int measure(const std::string& w, size_t n) {
    int m = 0;
    size_t i = 0;
    while (i < n && isConsonant(w, i)) ++i;
    while (i < n) {
        while (i < n && !isConsonant(w, i)) ++i;
        if (i >= n) break;
        while (i < n && isConsonant(w, i)) ++i;
        ++m;
    }
    return m;
}

bool hasVowel(const std::string& w, size_t n) {
    for (size_t i = 0; i < n; ++i)
        if (!isConsonant(w, i)) return true;
    return false;
}

bool endsWith(const std::string& w, std::string_view s) {
    return w.size() >= s.size() && w.compare(w.size() - s.size(), s.size(), s) == 0;
}

bool endsDoubleConsonant(const std::string& w) {
    const size_t n = w.size();
    return n >= 2 && w[n - 1] == w[n - 2] && isConsonant(w, n - 1);
}

// consonant-vowel-consonant at the end, the last not w, x or y ("hop", "wav", "tak").
bool endsCvc(const std::string& w) {
    const size_t n = w.size();
    if (n < 3 || !isConsonant(w, n - 1) || isConsonant(w, n - 2) || !isConsonant(w, n - 3))
        return false;
    const char c = w[n - 1];
    return c != 'w' && c != 'x' && c != 'y';
}

std::string stem(std::string w) {
    if (w.size() <= 3 || !isAsciiLower(w)) return w;
    // Step 1a: plurals and third person.
    if (endsWith(w, "sses"))
        w.resize(w.size() - 2);
    else if (endsWith(w, "ies"))
        w.resize(w.size() - 2);
    else if (endsWith(w, "ss")) {
    } else if (endsWith(w, "s") && !endsWith(w, "us") && !endsWith(w, "is"))
        w.pop_back();
    // Step 1b: -eed, -ed, -ing.
    bool restore = false;
    if (endsWith(w, "eed")) {
        if (measure(w, w.size() - 3) > 0) w.pop_back();
    } else if (endsWith(w, "ed") && hasVowel(w, w.size() - 2)) {
        w.resize(w.size() - 2);
        restore = true;
    } else if (endsWith(w, "ing") && hasVowel(w, w.size() - 3)) {
        w.resize(w.size() - 3);
        restore = true;
    }
    if (restore) {
        if (endsWith(w, "at") || endsWith(w, "bl") || endsWith(w, "iz")) {
            w.push_back('e');
        } else if (endsDoubleConsonant(w) && !endsWith(w, "l") && !endsWith(w, "s") &&
                   !endsWith(w, "z")) {
            w.pop_back();
        } else if (measure(w, w.size()) == 1 && endsCvc(w)) {
            w.push_back('e');
        }
    }
    // Step 1c: a final y after a vowel-bearing stem becomes i (carry / carries / carried).
    if (endsWith(w, "y") && hasVowel(w, w.size() - 1)) w.back() = 'i';
    // Step 5: a final silent e, and a final double l.
    if (endsWith(w, "e") && w.size() > 1) {
        const int m = measure(w, w.size() - 1);
        std::string without = w.substr(0, w.size() - 1);
        if (m > 1 || (m == 1 && !endsCvc(without))) w = without;
    }
    if (measure(w, w.size()) > 1 && endsWith(w, "ll")) w.pop_back();
    return w;
}

// Contractions split off by splitWords ("doesn't" -> "does" + "not").
bool expandContraction(const std::string& word, std::vector<std::string>& out) {
    static const std::pair<std::string_view, std::string_view> kSuffixes[] = {
        {"n't", "not"}, {"'re", "are"},  {"'ll", "will"}, {"'ve", "have"},
        {"'m", "am"},   {"'d", "would"}, {"'s", ""},
    };
    if (word == "can't") {
        out.insert(out.end(), {"can", "not"});
        return true;
    }
    if (word == "won't") {
        out.insert(out.end(), {"will", "not"});
        return true;
    }
    for (const auto& [suffix, expansion] : kSuffixes) {
        if (word.size() > suffix.size() && endsWith(word, suffix)) {
            out.push_back(word.substr(0, word.size() - suffix.size()));
            if (!expansion.empty()) out.emplace_back(expansion);  // "'s": possessive, dropped
            return true;
        }
    }
    return false;
}

[[noreturn]] void failVocabulary(const std::string& source, const std::string& what) {
    throw std::runtime_error(source + ": " + what);
}

}  // namespace

std::vector<std::string> WordVocabulary::splitWords(std::string_view text) {
    if (text.size() > kMaxTextBytes)
        throw std::runtime_error("text of " + std::to_string(text.size()) +
                                 " bytes exceeds the limit of " + std::to_string(kMaxTextBytes));
    const auto lowered = unicode::pythonLower(io::decodeUtf8(text, "text"));
    std::vector<std::string> words;
    std::u32string current;
    auto flush = [&]() {
        // Apostrophes only join letters ("doesn't"); leading / trailing ones are quotes.
        while (!current.empty() && current.back() == U'\'') current.pop_back();
        size_t start = 0;
        while (start < current.size() && current[start] == U'\'') ++start;
        if (start < current.size()) {
            std::string word = io::encodeUtf8(std::u32string_view(current).substr(start));
            if (!expandContraction(word, words)) words.push_back(std::move(word));
        }
        current.clear();
    };
    for (char32_t c : lowered) {
        if (c == U'\u2019') c = U'\'';  // typographic apostrophe
        if (unicode::isLetter(c) || unicode::isNumber(c) || c == U'\'')
            current.push_back(c);
        else
            flush();
    }
    flush();
    for (auto& w : words)  // a word longer than the limit is cut, so it still counts as a word
        if (w.size() > kMaxWordBytes) {
            auto cps = io::decodeUtf8(w);
            while (io::encodeUtf8(cps).size() > kMaxWordBytes) cps.pop_back();
            w = io::encodeUtf8(cps);
        }
    return words;
}

std::string WordVocabulary::normalizeWord(std::string_view word) {
    // Irregular form or stem, repeated to a fixed point so that normalizing a key returns it.
    std::string w(word);
    const auto& irregular = irregularForms();
    for (int round = 0; round < 4; ++round) {
        std::string next;
        if (const auto it = irregular.find(w); it != irregular.end()) {
            if (it->second == w) return w;  // listed as final ("this", "his": not plurals)
            next = it->second;
        }
        next = stem(next.empty() ? w : next);
        if (next == w) break;
        w = std::move(next);
    }
    return w;
}

WordVocabulary WordVocabulary::build(const std::vector<std::string>& captions, int64_t minCount,
                                     size_t maxWords) {
    if (minCount < 1) throw std::runtime_error("word vocabulary: minCount must be at least 1");
    std::map<std::string, int64_t> counts;
    for (size_t i = 0; i < captions.size(); ++i) {
        std::vector<std::string> words;
        try {
            words = splitWords(captions[i]);
        } catch (const std::runtime_error& e) {
            throw std::runtime_error("word vocabulary: caption " + std::to_string(i) + ": " +
                                     e.what());
        }
        for (const auto& w : words) ++counts[normalizeWord(w)];
    }
    std::vector<std::pair<std::string, int64_t>> sorted(counts.begin(), counts.end());
    std::stable_sort(sorted.begin(), sorted.end(),
                     [](const auto& a, const auto& b) { return a.second > b.second; });
    std::vector<std::string> keys;
    std::vector<int64_t> keyCounts;
    for (const auto& [key, count] : sorted) {
        if (count < minCount || keys.size() >= std::min(maxWords, kMaxSize - kNumSpecial)) break;
        keys.push_back(key);
        keyCounts.push_back(count);
    }
    auto vocab = fromKeys(keys);
    for (size_t i = 0; i < keyCounts.size(); ++i) vocab.counts_[kNumSpecial + i] = keyCounts[i];
    return vocab;
}

WordVocabulary WordVocabulary::fromKeys(const std::vector<std::string>& keys,
                                        const std::string& source) {
    if (keys.size() > kMaxSize - kNumSpecial)
        failVocabulary(source, std::to_string(keys.size()) + " words exceed the limit of " +
                                   std::to_string(kMaxSize - kNumSpecial));
    WordVocabulary v;
    for (const char* special : kSpecialTokens) v.tokens_.emplace_back(special);
    for (size_t i = 0; i < keys.size(); ++i) {
        const auto& key = keys[i];
        const std::string where = "word " + std::to_string(i + kNumSpecial);
        if (key.empty() || key.size() > kMaxWordBytes)
            failVocabulary(source, where + ": empty or longer than " +
                                       std::to_string(kMaxWordBytes) + " bytes");
        if (!io::isValidUtf8(key)) failVocabulary(source, where + ": not valid UTF-8");
        const auto split = splitWords(key);
        if (split.size() != 1 || normalizeWord(split[0]) != key)
            failVocabulary(source,
                           where + " '" + key + "': not a normalised word (expected '" +
                               (split.size() == 1 ? normalizeWord(split[0]) : std::string("?")) +
                               "')");
        v.tokens_.push_back(key);
    }
    v.counts_.assign(v.tokens_.size(), 0);
    for (size_t i = 0; i < v.tokens_.size(); ++i)
        if (!v.index_.emplace(v.tokens_[i], int32_t(i)).second)
            failVocabulary(source,
                           "word " + std::to_string(i) + " '" + v.tokens_[i] + "' is listed twice");
    return v;
}

WordVocabulary::Encoded WordVocabulary::encode(std::string_view text) const {
    Encoded out;
    out.words = splitWords(text);
    out.ids.reserve(out.words.size());
    for (const auto& w : out.words) {
        const int32_t id = idOf(normalizeWord(w));
        out.ids.push_back(id);
        if (id == kUnk) out.unknown.push_back(w);
    }
    return out;
}

int32_t WordVocabulary::idOf(std::string_view key) const {
    const auto it = index_.find(std::string(key));
    return it == index_.end() || it->second < kNumSpecial ? kUnk : it->second;
}

const std::string& WordVocabulary::token(int32_t id) const {
    if (id < 0 || id >= size())
        throw std::runtime_error("word vocabulary: id " + std::to_string(id) + " outside 0.." +
                                 std::to_string(size() - 1));
    return tokens_[size_t(id)];
}

nlohmann::json WordVocabulary::toJson() const {
    nlohmann::json words = nlohmann::json::array();
    for (size_t i = kNumSpecial; i < tokens_.size(); ++i)
        words.push_back({{"word", tokens_[i]}, {"count", counts_[i]}});
    return {{"format", kFormat}, {"version", 1}, {"specials", kSpecialTokens}, {"words", words}};
}

WordVocabulary WordVocabulary::fromJson(const nlohmann::json& json, const std::string& source) {
    if (!json.is_object()) failVocabulary(source, "expected a JSON object");
    const auto format = json.find("format");
    if (format == json.end() || !format->is_string() || format->get<std::string>() != kFormat)
        failVocabulary(source, "field 'format': expected \"" + std::string(kFormat) + "\"");
    const auto version = json.find("version");
    if (version == json.end() || !version->is_number_integer() || version->get<int64_t>() != 1)
        failVocabulary(source, "field 'version': expected 1");
    const auto specials = json.find("specials");
    if (specials == json.end() || !specials->is_array() || specials->size() != kNumSpecial)
        failVocabulary(source, "field 'specials': expected [\"<pad>\", \"<unk>\", \"<bos>\"]");
    for (size_t i = 0; i < kNumSpecial; ++i)
        if (!(*specials)[i].is_string() || (*specials)[i].get<std::string>() != kSpecialTokens[i])
            failVocabulary(source, "field 'specials': entry " + std::to_string(i) + " must be \"" +
                                       kSpecialTokens[i] + "\"");
    const auto words = json.find("words");
    if (words == json.end() || !words->is_array())
        failVocabulary(source, "field 'words': expected an array");
    if (words->size() > kMaxSize - kNumSpecial)
        failVocabulary(source, "field 'words': " + std::to_string(words->size()) +
                                   " entries exceed the limit");
    std::vector<std::string> keys;
    std::vector<int64_t> counts;
    for (size_t i = 0; i < words->size(); ++i) {
        const auto& entry = (*words)[i];
        const std::string where = "field 'words' entry " + std::to_string(i);
        if (!entry.is_object()) failVocabulary(source, where + ": expected an object");
        const auto word = entry.find("word");
        if (word == entry.end() || !word->is_string())
            failVocabulary(source, where + ": field 'word': expected a string");
        const auto count = entry.find("count");
        if (count == entry.end() || !count->is_number_integer() || count->get<int64_t>() < 0)
            failVocabulary(source, where + ": field 'count': expected a non-negative integer");
        keys.push_back(word->get<std::string>());
        counts.push_back(count->get<int64_t>());
    }
    auto vocab = fromKeys(keys, source);
    for (size_t i = 0; i < counts.size(); ++i) vocab.counts_[kNumSpecial + i] = counts[i];
    return vocab;
}

void WordVocabulary::save(const std::filesystem::path& path) const {
    come::writeFileAtomically(path, toJson().dump(1) + "\n");
}

WordVocabulary WordVocabulary::load(const std::filesystem::path& path) {
    const std::string text = come::readFileLimited(path, kMaxFileBytes);
    nlohmann::json json;
    // Depth is bounded (a valid file nests three levels) so hostile input cannot recurse deeply.
    auto limitDepth = [&](int depth, nlohmann::json::parse_event_t, nlohmann::json&) {
        if (depth > 4) failVocabulary(path.string(), "JSON nests too deeply");
        return true;
    };
    try {
        json = nlohmann::json::parse(text, limitDepth);
    } catch (const nlohmann::json::exception& e) {
        failVocabulary(path.string(), std::string("not valid JSON: ") + e.what());
    }
    return fromJson(json, path.string());
}

}  // namespace come::text
