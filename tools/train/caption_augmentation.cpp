#include "train/caption_augmentation.hpp"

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

std::map<std::string, std::vector<std::string>> synonymsFromJson(const json& table,
                                                                 const std::string& source) {
    if (!table.is_object()) json_fields::fail(source, "synonyms", "must be a JSON object");
    if (table.size() > kMaxSynonymWords)
        json_fields::fail(source, "synonyms", "more than 10000 words");
    std::map<std::string, std::vector<std::string>> out;
    for (const auto& [word, replacements] : table.items()) {
        const std::string field = "synonyms." + word;
        if (word.empty()) json_fields::fail(source, field, "empty word");
        for (char c : word)
            if (!isWordChar(c) || std::isupper(static_cast<unsigned char>(c)))
                json_fields::fail(source, field, "keys are lowercase words");
        if (!replacements.is_array() || replacements.empty())
            json_fields::fail(source, field, "must be a non-empty array of strings");
        for (const auto& r : replacements) {
            if (!r.is_string() || r.get<std::string>().empty() || r.get<std::string>().size() > 64)
                json_fields::fail(source, field, "replacements are strings of 1 to 64 bytes");
            out[word].push_back(r.get<std::string>());
        }
    }
    return out;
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
    if (synonyms.is_string()) {
        fs::path file = synonyms.get<std::string>();
        if (file.is_relative()) file = baseDir / file;
        const json doc =
            json_fields::parseStrict(readFileLimited(file, kMaxSynonymFileBytes), file.string(), 8);
        if (!doc.is_object()) json_fields::fail(file.string(), "", "must be a JSON object");
        json_fields::checkKeys(doc, {"format", "version", "description", "synonyms"}, file.string(),
                               "");
        json_fields::checkFormat(doc, "come-synonyms", 1, file.string());
        if (!doc.contains("synonyms")) json_fields::fail(file.string(), "synonyms", "missing");
        c.synonyms = synonymsFromJson(doc.at("synonyms"), file.string());
    } else {
        c.synonyms = synonymsFromJson(synonyms, where);
    }
    return c;
}

CaptionAugmenter::CaptionAugmenter(CaptionAugmentationConfig config, uint64_t seed)
    : config_(std::move(config)), seed_(seed) {}

std::string CaptionAugmenter::variant(const std::string& caption, int k) const {
    struct Piece {
        std::string text;
        const std::vector<std::string>* synonyms = nullptr;
    };
    std::vector<Piece> pieces;
    for (size_t i = 0; i < caption.size();) {
        size_t j = i;
        const bool word = isWordChar(caption[i]);
        while (j < caption.size() && isWordChar(caption[j]) == word) ++j;
        Piece p{caption.substr(i, j - i)};
        if (word) {
            std::string lower = p.text;
            for (char& c : lower) c = char(std::tolower(static_cast<unsigned char>(c)));
            const auto it = config_.synonyms.find(lower);
            if (it != config_.synonyms.end()) p.synonyms = &it->second;
        }
        pieces.push_back(std::move(p));
        i = j;
    }
    const uint64_t base = hashOf(caption, seed_ ^ mix(uint64_t(k) + 1));
    // Which words are swapped; if the draw swaps none, one candidate drawn from the hash is.
    std::vector<size_t> swapped, candidates;
    for (size_t i = 0; i < pieces.size(); ++i) {
        if (!pieces[i].synonyms) continue;
        candidates.push_back(i);
        if (unitOf(mix(base ^ (2 * i + 1))) < config_.swapProbability) swapped.push_back(i);
    }
    if (swapped.empty() && !candidates.empty())
        swapped.push_back(candidates[mix(base) % candidates.size()]);
    for (size_t i : swapped) {
        Piece& p = pieces[i];
        std::string r = (*p.synonyms)[mix(base ^ (2 * i + 2)) % p.synonyms->size()];
        if (std::isupper(static_cast<unsigned char>(p.text[0])))
            r[0] = char(std::toupper(static_cast<unsigned char>(r[0])));
        p.text = std::move(r);
    }
    std::string out;
    for (const Piece& p : pieces) out += p.text;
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
