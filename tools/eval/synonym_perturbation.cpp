#include "eval/synonym_perturbation.hpp"

#include <cctype>
#include <utility>

#include <nlohmann/json.hpp>

#include "come/skeleton/atomic_file.hpp"
#include "come/skeleton/json_fields.hpp"

namespace come::eval {
namespace {

using json_fields::fail;
using nlohmann::json;

constexpr int kMaxDepth = 6;
constexpr size_t kMaxWordBytes = 64;

bool isLetter(char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z');  // ASCII: locale-independent
}

std::string lowercase(std::string s) {
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

void checkKey(const std::string& key, const std::string& name) {
    if (key.empty() || key.size() > kMaxWordBytes)
        fail(name, "synonyms." + key, "a key must have 1..64 letters");
    for (char c : key)
        if (!(c >= 'a' && c <= 'z'))
            fail(name, "synonyms." + key, "a key must be one lowercase word (letters a-z)");
}

std::string replacementField(const json& value, const std::string& name, const std::string& field) {
    if (!value.is_string()) fail(name, field, "must be a string");
    const std::string s = value.get<std::string>();
    if (s.empty() || s.size() > kMaxWordBytes) fail(name, field, "must have 1..64 characters");
    if (!isLetter(s.front()) || !isLetter(s.back()))
        fail(name, field, "must begin and end with a letter");
    for (char c : s)
        if (!((c >= 'a' && c <= 'z') || c == ' ' || c == '-'))
            fail(name, field, "only lowercase letters, spaces and '-' are allowed");
    return s;
}

// FNV-1a over the caption, mixed with the word's index: stable across platforms and runs.
uint64_t choiceHash(const std::string& caption, size_t wordIndex) {
    uint64_t h = 1469598103934665603ull;
    for (char c : caption) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
    h = (h ^ (wordIndex + 0x9e37u)) * 1099511628211ull;
    return h ^ (h >> 29);
}

// [begin, end) of each run of ASCII letters: the words the table can swap.
std::vector<std::pair<size_t, size_t>> wordSpans(const std::string& caption) {
    std::vector<std::pair<size_t, size_t>> spans;
    for (size_t i = 0; i < caption.size();) {
        if (!isLetter(caption[i])) {
            ++i;
            continue;
        }
        const size_t begin = i;
        while (i < caption.size() && isLetter(caption[i])) ++i;
        spans.emplace_back(begin, i);
    }
    return spans;
}

}  // namespace

SynonymTable SynonymTable::parse(std::string_view jsonText, const std::string& name) {
    if (jsonText.size() > kMaxBytes) fail(name, "", "larger than 1 MiB");
    const json root = json_fields::parseStrict(jsonText, name, kMaxDepth);
    if (!root.is_object()) fail(name, "", "must be a JSON object");
    json_fields::checkKeys(root, {"format", "version", "description", "synonyms"}, name, "");
    json_fields::checkFormat(root, "come-synonyms", 1, name);
    SynonymTable table;
    table.description_ = json_fields::optionalString(root, "description", name);
    if (!root.contains("synonyms")) fail(name, "synonyms", "missing");
    const json& synonyms = root["synonyms"];
    if (!synonyms.is_object() || synonyms.empty() || synonyms.size() > kMaxEntries)
        fail(name, "synonyms", "must be an object of 1..5000 words");
    for (const auto& [key, value] : synonyms.items()) {
        checkKey(key, name);
        const std::string field = "synonyms." + key;
        if (!value.is_array() || value.empty() || value.size() > kMaxReplacements)
            fail(name, field, "must be an array of 1..8 replacements");
        std::vector<std::string> replacements;
        for (size_t i = 0; i < value.size(); ++i) {
            const std::string f = field + "[" + std::to_string(i) + "]";
            std::string r = replacementField(value[i], name, f);
            if (r == key) fail(name, f, "replaces the word with itself");
            replacements.push_back(std::move(r));
        }
        table.entries_.emplace(key, std::move(replacements));
    }
    // One pass swaps each word once: a replacement that is itself a key would make the result
    // depend on the order of application in any tool that re-applies the table.
    for (const auto& [key, replacements] : table.entries_)
        for (size_t i = 0; i < replacements.size(); ++i)
            if (table.entries_.count(replacements[i]))
                fail(name, "synonyms." + key + "[" + std::to_string(i) + "]",
                     "'" + replacements[i] + "' is itself a key of the table");
    return table;
}

SynonymTable SynonymTable::read(const std::filesystem::path& path) {
    return parse(readFileLimited(path, kMaxBytes), path.string());
}

std::string SynonymTable::perturb(const std::string& caption) const {
    std::string out;
    size_t copied = 0, wordIndex = 0;
    for (const auto& [begin, end] : wordSpans(caption)) {
        out.append(caption, copied, begin - copied);
        const std::string word = caption.substr(begin, end - begin);
        const auto it = entries_.find(lowercase(word));
        if (it == entries_.end()) {
            out += word;
        } else {
            const auto& options = it->second;
            std::string r = options[choiceHash(caption, wordIndex) % options.size()];
            if (std::isupper(static_cast<unsigned char>(word.front())))
                r.front() = static_cast<char>(std::toupper(static_cast<unsigned char>(r.front())));
            out += r;
        }
        ++wordIndex;
        copied = end;
    }
    out.append(caption, copied, std::string::npos);
    return out;
}

size_t SynonymTable::swappableWords(const std::string& caption) const {
    size_t n = 0;
    for (const auto& [begin, end] : wordSpans(caption))
        n += entries_.count(lowercase(caption.substr(begin, end - begin)));
    return n;
}

PerturbationCoverage perturbationCoverage(const SynonymTable& table,
                                          const std::vector<std::string>& captions) {
    PerturbationCoverage c;
    for (const auto& caption : captions) {
        const size_t swapped = table.swappableWords(caption);
        ++c.captions;
        c.changedCaptions += swapped > 0;
        c.swappedWords += swapped;
        c.words += wordSpans(caption).size();
    }
    return c;
}

}  // namespace come::eval
