#include "eval/suite_vocabulary.hpp"

#include <map>

#include "text/word_vocabulary.hpp"

namespace come::eval {

namespace {

using text::WordVocabulary;

const std::set<std::string> kFunctionTags = {"DET",   "PRON", "ADP", "CCONJ",
                                             "SCONJ", "PART", "AUX", "NUM"};

std::vector<std::string> keysOf(const std::string& sentence) {
    std::vector<std::string> keys;
    for (const auto& word : WordVocabulary::splitWords(sentence))
        keys.push_back(WordVocabulary::normalizeWord(word));
    return keys;
}

std::string without(std::string s, const std::string& placeholder) {
    for (size_t at = s.find(placeholder); at != std::string::npos; at = s.find(placeholder))
        s.replace(at, placeholder.size(), " ");
    return s;
}

// True when the captions of style `a` can say what those of `b` say: the same style, or one
// sharing a subject or manner phrase ("old" and "elderly" both give "an elderly person").
bool worded(const CaptionTable& table, const std::string& a, const std::string& b) {
    if (a == b) return true;
    const auto x = table.styles.find(a), y = table.styles.find(b);
    if (x == table.styles.end() || y == table.styles.end()) return false;
    for (const auto& phrase : x->second.subjects)
        for (const auto& other : y->second.subjects)
            if (phrase == other) return true;
    for (const auto& phrase : x->second.manners)
        for (const auto& other : y->second.manners)
            if (phrase == other) return true;
    return false;
}

}  // namespace

std::set<std::string> trainingWordKeys(const CaptionTable& table) {
    std::set<std::string> keys;
    auto add = [&](const std::string& phrase) {
        for (auto& k : keysOf(phrase)) keys.insert(std::move(k));
    };
    for (const auto& [content, templates] : table.contents)
        for (const auto& t : templates) add(without(without(t, "{subject}"), "{manner}"));
    for (const auto& [name, style] : table.styles) {
        for (const auto& s : style.subjects) add(s);
        for (const auto& m : style.manners) add(m);
    }
    return keys;
}

std::vector<std::string> suiteVocabularyProblems(
    const PromptSuite& suite, const CaptionTable& table,
    const std::set<std::pair<std::string, std::string>>& captured) {
    const std::set<std::string> training = trainingWordKeys(table);
    std::set<std::string> allowed;  // training keys a paraphrase may share
    for (const auto& [word, lemmaAndTag] : table.lexicon)
        if (kFunctionTags.count(lemmaAndTag.second))
            allowed.insert(WordVocabulary::normalizeWord(word));
    for (const auto& word : suite.sharedWords) allowed.insert(WordVocabulary::normalizeWord(word));

    std::vector<std::string> problems;
    for (size_t i = 0; i < suite.prompts.size(); ++i) {
        const SuitePrompt& p = suite.prompts[i];
        const std::string where = "prompts[" + std::to_string(i) + "] \"" + p.text + "\": ";
        const auto words = WordVocabulary::splitWords(p.text);
        if (p.kind == PromptKind::kParaphrase) {
            bool novel = false;
            for (const auto& w : words) {
                const std::string key = WordVocabulary::normalizeWord(w);
                if (!training.count(key))
                    novel = true;
                else if (!allowed.count(key))
                    problems.push_back(where + "'" + w + "' occurs in the training captions");
            }
            if (!novel) problems.push_back(where + "no word outside the training captions");
            continue;
        }
        for (const auto& w : words)
            if (!training.count(WordVocabulary::normalizeWord(w)))
                problems.push_back(where + "'" + w + "' is not in the training captions");
        if (p.kind != PromptKind::kUnseenCombination) continue;
        if (!table.styles.count(p.style))
            problems.push_back(where + "style '" + p.style + "' is not a caption style");
        for (const auto& [content, style] : captured)
            if (content == p.content && worded(table, style, p.style))
                problems.push_back(where + "'" + p.content + "' was captured in style '" + style +
                                   "'" +
                                   (style == p.style ? "" : ", worded like '" + p.style + "'"));
    }
    return problems;
}

std::set<std::pair<std::string, std::string>> capturedPairs(const std::vector<std::string>& files) {
    std::set<std::pair<std::string, std::string>> pairs;
    for (const auto& file : files) {
        std::string name = file.substr(file.find_last_of('/') + 1);
        if (name.size() < 4 || name.compare(name.size() - 4, 4, ".bvh") != 0) continue;
        name.resize(name.size() - 4);
        // dataset-N_CONTENT_STYLE_TAKE
        const size_t a = name.find('_'), d = name.rfind('_');
        if (a == std::string::npos || d == std::string::npos || d <= a) continue;
        const size_t c = name.rfind('_', d - 1);
        if (c == std::string::npos || c <= a) continue;
        pairs.insert({name.substr(a + 1, c - a - 1), name.substr(c + 1, d - c - 1)});
    }
    return pairs;
}

}  // namespace come::eval
