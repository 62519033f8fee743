#include "train/caption_augmentation.hpp"

#include <algorithm>
#include <cctype>
#include <stdexcept>

#include "come/skeleton/atomic_file.hpp"
#include "come/skeleton/json_fields.hpp"

namespace come::train {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr size_t kMaxSynonymFileBytes = 1 << 20;
constexpr size_t kMaxSynonymWords = 10000;
constexpr size_t kMaxEntryBytes = 128;
constexpr size_t kMaxPhraseWords = 16;

// FNV-1a then splitmix64: a hash that is the same on every platform and library.
uint64_t mix(uint64_t h) {
    h += 0x9e3779b97f4a7c15ull;
    h = (h ^ (h >> 30)) * 0xbf58476d1ce4e5b9ull;
    h = (h ^ (h >> 27)) * 0x94d049bb133111ebull;
    return h ^ (h >> 31);
}

uint64_t hashOf(const std::string& text, uint64_t seed) {
    uint64_t h = 1469598103934665603ull ^ mix(seed);
    for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
    return mix(h);
}

double unitOf(uint64_t h) {
    return double(h >> 11) * (1.0 / 9007199254740992.0);
}

bool isWordChar(char c) {
    return std::isalpha(static_cast<unsigned char>(c)) || c == '\'' || c == '-';
}

// Keys are one lowercase word or a phrase of such words separated by single spaces.
bool isKey(const std::string& key) {
    if (key.empty() || key.size() > kMaxEntryBytes || key.front() == ' ' || key.back() == ' ' ||
        size_t(std::count(key.begin(), key.end(), ' ')) >= kMaxPhraseWords)
        return false;
    for (size_t i = 0; i < key.size(); ++i) {
        const char c = key[i];
        if (c == ' ' ? key[i + 1] == ' '
                     : (!isWordChar(c) || std::isupper(static_cast<unsigned char>(c))))
            return false;
    }
    return true;
}

void addSynonyms(const json& table, const std::string& source,
                 std::map<std::string, std::vector<std::string>>& out) {
    if (!table.is_object()) json_fields::fail(source, "synonyms", "must be a JSON object");
    for (const auto& [key, replacements] : table.items()) {
        const std::string field = "synonyms." + key;
        if (!isKey(key))
            json_fields::fail(source, field,
                              "keys are lowercase words or phrases of up to 16 of them (single "
                              "spaces, at most 128 bytes)");
        if (!replacements.is_array() || replacements.empty())
            json_fields::fail(source, field, "must be a non-empty array of strings");
        for (const auto& r : replacements) {
            if (!r.is_string() || r.get<std::string>().empty() ||
                r.get<std::string>().size() > kMaxEntryBytes)
                json_fields::fail(source, field, "replacements are strings of 1 to 128 bytes");
            out[key].push_back(r.get<std::string>());
        }
        if (out.size() > kMaxSynonymWords)
            json_fields::fail(source, "synonyms", "more than 10000 words and phrases");
    }
}

// One source of the "synonyms" field: an inline table or a come-synonyms file.
void addSynonymSource(const json& source, const std::string& where, const fs::path& baseDir,
                      std::map<std::string, std::vector<std::string>>& out) {
    if (!source.is_string()) return addSynonyms(source, where, out);
    fs::path file = source.get<std::string>();
    if (file.is_relative()) file = baseDir / file;
    const json doc =
        json_fields::parseStrict(readFileLimited(file, kMaxSynonymFileBytes), file.string(), 8);
    if (!doc.is_object()) json_fields::fail(file.string(), "", "must be a JSON object");
    json_fields::checkKeys(doc, {"format", "version", "description", "synonyms"}, file.string(),
                           "");
    json_fields::checkFormat(doc, "come-synonyms", 1, file.string());
    if (!doc.contains("synonyms")) json_fields::fail(file.string(), "synonyms", "missing");
    addSynonyms(doc.at("synonyms"), file.string(), out);
}

}  // namespace

json CaptionAugmentationConfig::toJson() const {
    json table = json::object();
    for (const auto& [word, replacements] : synonyms) table[word] = replacements;
    return {{"probability", probability},
            {"variants", variants},
            {"swap_probability", swapProbability},
            {"synonyms", table}};
}

CaptionAugmentationConfig CaptionAugmentationConfig::fromJson(const json& j,
                                                              const std::string& source,
                                                              const fs::path& baseDir) {
    const std::string where = source + ": caption_augmentation";
    if (!j.is_object()) json_fields::fail(where, "", "must be a JSON object");
    json_fields::checkKeys(j, {"probability", "variants", "swap_probability", "synonyms"}, where,
                           "");
    CaptionAugmentationConfig c;
    const auto number = [&](const char* key, double fallback, double lo, double hi) {
        return json_fields::optionalNumberIn(j, key, fallback, lo, hi, where);
    };
    c.probability = number("probability", c.probability, 0.0, 1.0);
    c.swapProbability = number("swap_probability", c.swapProbability, 0.0, 1.0);
    const double variants = number("variants", c.variants, 1.0, 64.0);
    if (variants != double(int(variants))) json_fields::fail(where, "variants", "not an integer");
    c.variants = int(variants);
    if (!j.contains("synonyms")) json_fields::fail(where, "synonyms", "missing");
    const json& synonyms = j.at("synonyms");
    if (synonyms.is_array()) {
        if (synonyms.empty()) json_fields::fail(where, "synonyms", "an empty list");
        for (const json& source : synonyms) addSynonymSource(source, where, baseDir, c.synonyms);
    } else {
        addSynonymSource(synonyms, where, baseDir, c.synonyms);
    }
    return c;
}

CaptionAugmenter::CaptionAugmenter(CaptionAugmentationConfig config, uint64_t seed)
    : config_(std::move(config)), seed_(seed) {}

std::string CaptionAugmenter::variant(const std::string& caption, int k) const {
    // The caption as alternating word and separator pieces.
    std::vector<std::string> pieces;
    for (size_t i = 0; i < caption.size();) {
        size_t j = i;
        const bool word = isWordChar(caption[i]);
        while (j < caption.size() && isWordChar(caption[j]) == word) ++j;
        pieces.push_back(caption.substr(i, j - i));
        i = j;
    }
    const auto lower = [](std::string text) {
        for (char& c : text) c = char(std::tolower(static_cast<unsigned char>(c)));
        return text;
    };
    // Spans a key matches, the longest at each word first: words joined by single spaces.
    struct Span {
        size_t begin, end;  // pieces [begin, end)
        const std::vector<std::string>* synonyms;
    };
    std::vector<Span> spans;
    for (size_t i = 0; i < pieces.size();) {
        if (!isWordChar(pieces[i][0])) {
            ++i;
            continue;
        }
        std::string phrase = lower(pieces[i]);
        size_t bestEnd = 0;
        const std::vector<std::string>* best = nullptr;
        for (size_t end = i + 1, words = 1;; end += 2, ++words) {
            const auto it = config_.synonyms.find(phrase);
            if (it != config_.synonyms.end()) best = &it->second, bestEnd = end;
            if (words == kMaxPhraseWords || end + 1 >= pieces.size() || pieces[end] != " ") break;
            phrase += " " + lower(pieces[end + 1]);
        }
        if (best) {
            spans.push_back({i, bestEnd, best});
            i = bestEnd;
        } else {
            ++i;
        }
    }
    const uint64_t base = hashOf(caption, seed_ ^ mix(uint64_t(k) + 1));
    // Which spans are swapped; if the draw swaps none, one drawn from the hash is.
    std::vector<const Span*> swapped;
    for (const Span& span : spans)
        if (unitOf(mix(base ^ (2 * span.begin + 1))) < config_.swapProbability)
            swapped.push_back(&span);
    if (swapped.empty() && !spans.empty()) swapped.push_back(&spans[mix(base) % spans.size()]);
    for (const Span* span : swapped) {
        const auto& synonyms = *span->synonyms;
        std::string r = synonyms[mix(base ^ (2 * span->begin + 2)) % synonyms.size()];
        if (std::isupper(static_cast<unsigned char>(pieces[span->begin][0])))
            r[0] = char(std::toupper(static_cast<unsigned char>(r[0])));
        pieces[span->begin] = std::move(r);
        for (size_t i = span->begin + 1; i < span->end; ++i) pieces[i].clear();
    }
    std::string out;
    for (const std::string& piece : pieces) out += piece;
    return out;
}

std::string CaptionAugmenter::pick(const std::string& caption, int64_t step,
                                   int64_t position) const {
    if (!config_.enabled() || caption.empty()) return caption;
    const uint64_t h =
        hashOf(caption, seed_ ^ mix(uint64_t(step) * 1000003ull + uint64_t(position)));
    if (unitOf(h) >= config_.probability) return caption;
    return variant(caption, int(mix(h) % uint64_t(config_.variants)));
}

}  // namespace come::train
