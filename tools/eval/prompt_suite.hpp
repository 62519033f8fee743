#pragma once
// A prompt suite for `come eval-prompts`: prompts a user would type, each with the content it
// asks for and the joint-space checks (content_checks.hpp) its clips must pass. Three kinds:
//   "in-vocabulary"       worded as the training captions are (assets/captions/bandai.json)
//   "paraphrase"          everyday wordings whose action words no training caption contains
//   "unseen-combination"  a content with a style it was never captured in ("an elderly person
//                         kicks"), worded in training words
// JSON (unknown fields are errors; errors read "FILE: field PATH: what"):
// {
//   "format": "come-prompt-suite", "version": 1,
//   "description": "...",                              // optional free text
//   "seconds": 6.0,                                    // default clip length, 2..9.8
//   "shared_words": ["left", "right", "hand", ...],    // training words paraphrases may use
//   "prompts": [
//     {"text": "A person walks forward and turns left.", "kind": "in-vocabulary",
//      "content": "walk-turn-left", "checks": ["walk", "turn-left"],
//      "style": "elderly",                             // required for unseen-combination
//      "seconds": 8.0}                                 // optional
//   ]
// }
// `content` is a Bandai Namco content label (the report compares with real takes of it).
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace come::eval {

enum class PromptKind { kInVocabulary, kParaphrase, kUnseenCombination };
inline constexpr int kPromptKinds = 3;
std::string promptKindName(PromptKind kind);  // "in-vocabulary", "paraphrase", ...

struct SuitePrompt {
    std::string text;
    PromptKind kind = PromptKind::kInVocabulary;
    std::string content;
    std::vector<std::string> checks;
    std::string style;  // unseen-combination only
    float seconds = 6.0f;
};

struct PromptSuite {
    std::string description;
    float seconds = 6.0f;
    std::vector<std::string> sharedWords;
    std::vector<SuitePrompt> prompts;
};

inline constexpr size_t kMaxSuitePrompts = 2000;
inline constexpr size_t kMaxPromptTextBytes = 1000;
inline constexpr size_t kMaxSuiteBytes = 4 << 20;

PromptSuite parsePromptSuite(std::string_view json, const std::string& nameForErrors);
PromptSuite readPromptSuite(const std::filesystem::path& path);

}  // namespace come::eval
