#pragma once
// Captions composed from motion labels: per-content sentence templates ("{subject} waves the
// right hand {manner}.") filled with per-style subject and manner phrases ("an elderly person",
// "slowly and carefully"), so every content x style pair yields several distinct natural
// sentences. Each sentence is written as a HumanML3D text line
// "Sentence.#lemma/POS lemma/POS ...#0.0#0.0" with part-of-speech tags from the table's own
// lexicon (Universal POS tags, lemmas lowercase, punctuation dropped, as spaCy writes them in
// HumanML3D's texts).
//
// JSON (unknown fields are errors; every word of every composed sentence must be in the lexicon):
// {
//   "format": "come-captions", "version": 1,
//   "attribution": "...", "pos_tags": "...",            // optional free text
//   "lexicon": {"walks": ["walk", "VERB"], "a": "DET"},  // word -> POS, or [lemma, POS]
//   "styles": {"old": {"subjects": ["an old person", ...], "manners": ["slowly", ...]}},
//   "contents": {"walk": ["{subject} walks forward {manner}.", ...]}   // >= 4 distinct each
// }
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace come {

struct CaptionStyle {
    std::vector<std::string> subjects;  // noun phrases, singular third person
    std::vector<std::string> manners;   // adverbial phrases placed at the end
};

struct CaptionTable {
    std::map<std::string, std::pair<std::string, std::string>> lexicon;  // word -> lemma, POS
    std::map<std::string, CaptionStyle> styles;
    std::map<std::string, std::vector<std::string>> contents;  // templates
};

inline constexpr int kMinCaptionsPerPair = 4;

// Parses and validates the whole table (all compositions are checked against the lexicon).
// Errors: std::runtime_error "NAME: field PATH: what" (e.g. "field contents.walk[2]: ...").
CaptionTable parseCaptionTable(std::string_view json, const std::string& nameForErrors);
CaptionTable readCaptionTable(const std::filesystem::path& path);

// Distinct sentences (first letter capitalised, ending in '.') for a content and a style; at
// least kMinCaptionsPerPair. `variant` (e.g. the take number) rotates which subject and manner
// each template gets, so that takes of one pair do not all share the same wording. Throws
// std::runtime_error naming an unknown content or style.
std::vector<std::string> composeCaptions(const CaptionTable& table, const std::string& content,
                                         const std::string& style, int variant = 0);

// "lemma/POS lemma/POS ..." of a sentence; throws naming a word missing from the lexicon.
std::string posTags(const CaptionTable& table, std::string_view sentence);

// One HumanML3D text line: "sentence#tags#start#end" (start/end in seconds, 0 = whole clip).
std::string captionLine(const std::string& sentence, const std::string& tags, double start = 0.0,
                        double end = 0.0);

// Whether a text line ("sentence#tags#start#end") covers only part of its clip (start or end
// not 0).
bool isTimedCaptionLine(const std::string& line);

// The words of a sentence as the lexicon keys them: lowercase runs of letters and apostrophes.
std::vector<std::string> captionWords(std::string_view sentence);

}  // namespace come
