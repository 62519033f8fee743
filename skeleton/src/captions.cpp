#include "come/skeleton/captions.hpp"
#include "come/skeleton/json_fields.hpp"

#include <cctype>
#include <cstdio>
#include <set>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "come/skeleton/atomic_file.hpp"

namespace come {

namespace {

using nlohmann::json;

constexpr size_t kMaxTableBytes = 4 << 20;
constexpr size_t kMaxEntries = 4096;
constexpr size_t kMaxPhrase = 300;

const std::set<std::string> kPosTags = {"ADJ",  "ADP",   "ADV",   "AUX",  "CCONJ",
                                        "DET",  "INTJ",  "NOUN",  "NUM",  "PART",
                                        "PRON", "PROPN", "SCONJ", "VERB", "X"};

using json_fields::checkKeys;
using json_fields::fail;

// Phrases are lowercase words, spaces, and in templates the two placeholders and a final '.'.
std::string phrase(const json& value, const std::string& name, const std::string& field) {
    if (!value.is_string()) fail(name, field, "must be a string");
    const std::string s = value.get<std::string>();
    if (s.empty() || s.size() > kMaxPhrase)
        fail(name, field, "must have 1.." + std::to_string(kMaxPhrase) + " characters");
    for (char c : s)
        if (!(std::islower(static_cast<unsigned char>(c)) || c == ' ' || c == '\'' || c == '-' ||
              c == ',' || c == '.' || c == '{' || c == '}' || c == '_'))
            fail(name, field, "only lowercase letters, spaces and , . ' - are allowed");
    if (s.front() == ' ' || s.back() == ' ' || s.find("  ") != std::string::npos)
        fail(name, field, "stray spaces");
    if (s.find('#') != std::string::npos) fail(name, field, "'#' is the line separator");
    return s;
}

std::vector<std::string> phraseList(const json& value, const std::string& name,
                                    const std::string& field, size_t minCount) {
    if (!value.is_array()) fail(name, field, "must be an array of strings");
    if (value.size() < minCount || value.size() > 64)
        fail(name, field, "must hold " + std::to_string(minCount) + "..64 entries");
    std::vector<std::string> out;
    std::set<std::string> seen;
    for (size_t i = 0; i < value.size(); ++i) {
        const std::string f = field + "[" + std::to_string(i) + "]";
        out.push_back(phrase(value[i], name, f));
        if (!seen.insert(out.back()).second) fail(name, f, "duplicate entry");
    }
    return out;
}

size_t countOf(const std::string& s, const std::string& what) {
    size_t n = 0;
    for (size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
    return n;
}

std::string fill(const std::string& templ, const std::string& subject, const std::string& manner) {
    std::string out = templ;
    out.replace(out.find("{subject}"), 9, subject);
    out.replace(out.find("{manner}"), 8, manner);
    if (!out.empty()) out[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(out[0])));
    return out;
}

}  // namespace

std::vector<std::string> captionWords(std::string_view sentence) {
    std::vector<std::string> words;
    std::string word;
    for (char c : sentence) {
        const auto u = static_cast<unsigned char>(c);
        if (std::isalpha(u) || c == '\'') {
            word.push_back(static_cast<char>(std::tolower(u)));
        } else if (!word.empty()) {
            words.push_back(std::move(word));
            word.clear();
        }
    }
    if (!word.empty()) words.push_back(std::move(word));
    return words;
}

CaptionTable parseCaptionTable(std::string_view text, const std::string& name) {
    if (text.size() > kMaxTableBytes) fail(name, "", "caption table larger than 4 MiB");
    // A table nests four levels (styles.old.subjects[i]); duplicate keys would hide entries.
    const json root = json_fields::parseStrict(text, name, 8);
    if (!root.is_object()) fail(name, "", "the caption table must be a JSON object");
    checkKeys(root,
              {"format", "version", "attribution", "pos_tags", "lexicon", "styles", "contents"},
              name, "");
    for (const char* required : {"format", "version", "lexicon", "styles", "contents"})
        if (!root.contains(required)) fail(name, required, "missing");
    if (!root["format"].is_string() || root["format"].get<std::string>() != "come-captions")
        fail(name, "format", "must be \"come-captions\"");
    if (!root["version"].is_number_integer() || root["version"].get<int64_t>() != 1)
        fail(name, "version", "must be 1");
    for (const char* freeText : {"attribution", "pos_tags"})
        if (root.contains(freeText) && !root[freeText].is_string())
            fail(name, freeText, "must be a string");

    CaptionTable table;
    const json& lexicon = root["lexicon"];
    if (!lexicon.is_object() || lexicon.empty() || lexicon.size() > kMaxEntries)
        fail(name, "lexicon", "must be a non-empty object of at most 4096 words");
    for (const auto& item : lexicon.items()) {
        const std::string field = "lexicon." + item.key();
        const auto words = captionWords(item.key());
        if (words.size() != 1 || words[0] != item.key())
            fail(name, field, "must be one lowercase word");
        std::string lemma = item.key(), pos;
        if (item.value().is_string()) {
            pos = item.value().get<std::string>();
        } else if (item.value().is_array() && item.value().size() == 2 &&
                   item.value()[0].is_string() && item.value()[1].is_string()) {
            lemma = item.value()[0].get<std::string>();
            pos = item.value()[1].get<std::string>();
            const auto lemmaWords = captionWords(lemma);
            if (lemmaWords.size() != 1 || lemmaWords[0] != lemma)
                fail(name, field, "the lemma must be one lowercase word");
        } else {
            fail(name, field, "must be a POS tag or [lemma, POS tag]");
        }
        if (!kPosTags.count(pos)) fail(name, field, "unknown POS tag \"" + pos + "\"");
        table.lexicon[item.key()] = {lemma, pos};
    }

    const json& styles = root["styles"];
    if (!styles.is_object() || styles.empty() || styles.size() > kMaxEntries)
        fail(name, "styles", "must be a non-empty object");
    for (const auto& item : styles.items()) {
        const std::string field = "styles." + item.key();
        if (!item.value().is_object()) fail(name, field, "must be {\"subjects\", \"manners\"}");
        checkKeys(item.value(), {"subjects", "manners"}, name, field + ".");
        for (const char* required : {"subjects", "manners"})
            if (!item.value().contains(required)) fail(name, field + "." + required, "missing");
        CaptionStyle style;
        style.subjects = phraseList(item.value()["subjects"], name, field + ".subjects", 1);
        style.manners = phraseList(item.value()["manners"], name, field + ".manners", 1);
        for (const auto* list : {&style.subjects, &style.manners})
            for (const std::string& p : *list)
                if (p.find('{') != std::string::npos || p.find('.') != std::string::npos)
                    fail(name, field, "phrases hold no placeholders or '.'");
        table.styles[item.key()] = std::move(style);
    }

    const json& contents = root["contents"];
    if (!contents.is_object() || contents.empty() || contents.size() > kMaxEntries)
        fail(name, "contents", "must be a non-empty object");
    for (const auto& item : contents.items()) {
        const std::string field = "contents." + item.key();
        std::vector<std::string> templates =
            phraseList(item.value(), name, field, kMinCaptionsPerPair);
        for (size_t i = 0; i < templates.size(); ++i) {
            const std::string& t = templates[i];
            const std::string f = field + "[" + std::to_string(i) + "]";
            if (countOf(t, "{subject}") != 1 || countOf(t, "{manner}") != 1 ||
                countOf(t, "{") != 2 || countOf(t, "}") != 2)
                fail(name, f, "needs {subject} and {manner} exactly once each");
            if (t.back() != '.') fail(name, f, "must end with '.'");
        }
        table.contents[item.key()] = std::move(templates);
    }

    // Every word of every composition must be in the lexicon (checked once, here).
    for (const auto& [content, templates] : table.contents)
        for (size_t i = 0; i < templates.size(); ++i)
            for (const auto& [styleName, style] : table.styles)
                for (const auto* list : {&style.subjects, &style.manners})
                    for (const std::string& p : *list)
                        for (const std::string& w : captionWords(templates[i] + " " + p))
                            if (w != "subject" && w != "manner" && !table.lexicon.count(w))
                                fail(name, "lexicon",
                                     "no entry for \"" + w + "\" (used by contents." + content +
                                         " or styles." + styleName + ")");
    for (const auto& [content, templates] : table.contents)
        for (const auto& [styleName, style] : table.styles)
            if (composeCaptions(table, content, styleName).size() < kMinCaptionsPerPair)
                fail(name, "contents." + content,
                     "fewer than 4 distinct sentences with styles." + styleName);
    return table;
}

CaptionTable readCaptionTable(const std::filesystem::path& path) {
    return parseCaptionTable(readFileLimited(path, kMaxTableBytes), path.string());
}

std::vector<std::string> composeCaptions(const CaptionTable& table, const std::string& content,
                                         const std::string& style, int variant) {
    const auto c = table.contents.find(content);
    if (c == table.contents.end())
        throw std::runtime_error("captions: no templates for content \"" + content + "\"");
    const auto s = table.styles.find(style);
    if (s == table.styles.end())
        throw std::runtime_error("captions: no phrases for style \"" + style + "\"");
    const auto& templates = c->second;
    const auto& subjects = s->second.subjects;
    const auto& manners = s->second.manners;
    const size_t offset = static_cast<size_t>(variant < 0 ? -(variant + 1) : variant);
    std::vector<std::string> out;
    std::set<std::string> seen;
    // Template i gets subject i + offset and manner i + 2 * offset (cycling), so the subjects
    // and manners of a style are all used across the templates.
    for (size_t i = 0; i < templates.size(); ++i) {
        const std::string sentence = fill(templates[i], subjects[(i + offset) % subjects.size()],
                                          manners[(i + 2 * offset) % manners.size()]);
        if (seen.insert(sentence).second) out.push_back(sentence);
    }
    return out;  // templates are distinct and each holds its own words: all sentences differ
}

std::string posTags(const CaptionTable& table, std::string_view sentence) {
    std::string out;
    for (const std::string& w : captionWords(sentence)) {
        const auto it = table.lexicon.find(w);
        if (it == table.lexicon.end())
            throw std::runtime_error("captions: the lexicon has no entry for \"" + w + "\"");
        if (!out.empty()) out += ' ';
        out += it->second.first + "/" + it->second.second;
    }
    return out;
}

std::string captionLine(const std::string& sentence, const std::string& tags, double start,
                        double end) {
    char times[64];
    std::snprintf(times, sizeof times, "#%.1f#%.1f", start, end);
    return sentence + "#" + tags + times;
}

bool isTimedCaptionLine(const std::string& line) {
    const auto last = line.rfind('#');
    if (last == std::string::npos || last == 0) return false;
    const auto before = line.rfind('#', last - 1);
    if (before == std::string::npos) return false;
    const auto nonZero = [](const std::string& field) {
        try {
            return std::stod(field) != 0.0;
        } catch (const std::exception&) {
            return false;
        }
    };
    return nonZero(line.substr(before + 1, last - before - 1)) || nonZero(line.substr(last + 1));
}

}  // namespace come
