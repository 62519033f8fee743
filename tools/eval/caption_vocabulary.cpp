#include "eval/caption_vocabulary.hpp"

#include <cctype>
#include <stdexcept>

namespace come::eval {
namespace {

std::string lower(std::string s) {
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

const std::vector<std::string> kSpecials = {"<pad>", "<unk>", "<sos>", "<eos>"};

}  // namespace

std::vector<std::pair<std::string, std::string>> CaptionVocabulary::splitTokens(
    const DatasetText& text) {
    std::vector<std::pair<std::string, std::string>> out;
    if (!text.tokens.empty()) {
        for (const auto& t : text.tokens) {
            const size_t slash = t.rfind('/');
            if (slash == std::string::npos)
                out.emplace_back(lower(t), "X");
            else
                out.emplace_back(lower(t.substr(0, slash)), t.substr(slash + 1));
        }
    } else {
        std::string word;
        for (char c : text.caption + " ") {
            if (std::isalnum(static_cast<unsigned char>(c))) {
                word += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
            } else if (!word.empty()) {
                out.emplace_back(word, "X");
                word.clear();
            }
        }
    }
    if (out.size() > static_cast<size_t>(kMaxTokens)) out.resize(kMaxTokens);
    return out;
}

CaptionVocabulary CaptionVocabulary::build(const std::vector<const DatasetText*>& texts,
                                           int64_t minCount) {
    std::map<std::string, int64_t> wordCounts;
    std::map<std::string, int64_t> posCounts;
    for (const DatasetText* t : texts)
        for (const auto& [w, p] : splitTokens(*t)) {
            ++wordCounts[w];
            ++posCounts[p];
        }
    CaptionVocabulary v;
    v.words_ = kSpecials;
    v.pos_ = kSpecials;
    for (const auto& [w, c] : wordCounts)
        if (c >= minCount && v.words_.size() < kMaxWords) v.words_.push_back(w);
    for (const auto& [p, c] : posCounts) v.pos_.push_back(p);
    for (size_t i = 0; i < v.words_.size(); ++i) v.wordIds_[v.words_[i]] = static_cast<int32_t>(i);
    for (size_t i = 0; i < v.pos_.size(); ++i) v.posIds_[v.pos_[i]] = static_cast<int32_t>(i);
    return v;
}

CaptionVocabulary::Encoded CaptionVocabulary::encode(const DatasetText& text) const {
    Encoded e;
    e.words.push_back(kSos);
    e.pos.push_back(kSos);
    for (const auto& [w, p] : splitTokens(text)) {
        const auto wi = wordIds_.find(w);
        const auto pi = posIds_.find(p);
        e.words.push_back(wi == wordIds_.end() ? kUnk : wi->second);
        e.pos.push_back(pi == posIds_.end() ? kUnk : pi->second);
    }
    e.words.push_back(kEos);
    e.pos.push_back(kEos);
    return e;
}

nlohmann::json CaptionVocabulary::toJson() const {
    return {{"format", "come-eval-vocabulary"}, {"words", words_}, {"pos", pos_}};
}

CaptionVocabulary CaptionVocabulary::fromJson(const nlohmann::json& j, const std::string& source) {
    if (!j.is_object() || j.value("format", "") != "come-eval-vocabulary")
        throw std::runtime_error(source + ": not an evaluator vocabulary (field \"format\")");
    CaptionVocabulary v;
    for (const char* field : {"words", "pos"}) {
        const auto& list = j.contains(field) ? j.at(field) : nlohmann::json();
        if (!list.is_array() || list.size() < kNumSpecial || list.size() > kMaxWords)
            throw std::runtime_error(source + ": field \"" + field +
                                     "\" must be a list of 4 to 100000 strings");
        auto& out = std::string(field) == "words" ? v.words_ : v.pos_;
        auto& ids = std::string(field) == "words" ? v.wordIds_ : v.posIds_;
        for (size_t i = 0; i < list.size(); ++i) {
            if (!list[i].is_string() || list[i].get<std::string>().size() > 256)
                throw std::runtime_error(source + ": " + field + "[" + std::to_string(i) +
                                         "] is not a string of at most 256 bytes");
            const std::string s = list[i].get<std::string>();
            if (i < kNumSpecial && s != kSpecials[i])
                throw std::runtime_error(source + ": " + field + "[" + std::to_string(i) +
                                         "] must be " + kSpecials[i]);
            if (!ids.emplace(s, static_cast<int32_t>(i)).second)
                throw std::runtime_error(source + ": " + field + " repeats \"" + s + "\"");
            out.push_back(s);
        }
    }
    return v;
}

}  // namespace come::eval
