#pragma once
// Mechanical checks of a prompt suite's wording against the training captions (the caption
// table composes every training caption, so its templates, subjects and manners hold every
// training word). Words are compared as the default text encoder keys them
// (text::WordVocabulary::normalizeWord: lowercase, stemmed), so "strolled" and "strolls" are one
// word and "walking" is a training word because "walks" is.
//   paraphrase:          at least one word outside the training words, and no training word
//                        but function words (the caption lexicon's DET, PRON, ADP, CCONJ, SCONJ,
//                        PART, AUX, NUM) and the suite's shared_words (sides, body parts)
//   in-vocabulary and
//   unseen-combination:  training words only; an unseen combination's style is a caption style
//                        and, when the captured pairs are given, its content was captured
//                        neither in that style nor in a style that shares a subject or manner
//                        phrase with it (old and elderly say "an elderly person" alike)
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "come/skeleton/captions.hpp"
#include "eval/prompt_suite.hpp"

namespace come::eval {

// Keys of every word a training caption can contain.
std::set<std::string> trainingWordKeys(const CaptionTable& table);

// One line per problem, naming the prompt ("prompts[12] \"...\": ..."); empty when the suite
// keeps the rules above. `captured`: (content, style) pairs the dataset holds, or empty to skip
// that rule.
std::vector<std::string> suiteVocabularyProblems(
    const PromptSuite& suite, const CaptionTable& table,
    const std::set<std::pair<std::string, std::string>>& captured = {});

// The (content, style) pairs of a Bandai Namco file list: names like
// "dataset-1_kick_normal_001.bvh" (any folder prefix); other names are ignored.
std::set<std::pair<std::string, std::string>> capturedPairs(const std::vector<std::string>& files);

}  // namespace come::eval
