#pragma once
// Joint-space checks of what a clip shows ("does this clip walk? raise the right hand? kick?"),
// one per content the default model claims, each a few thresholds on ContentMeasures
// (content_measures.hpp). The thresholds were calibrated on the real Bandai Namco takes: each
// check passes on the takes of its content and fails on takes of clearly different contents
// (the calibration table is in the default model's card, section "Per-content checks").
// `come eval-prompts` runs them on generated clips; each check's `meaning` says in one sentence
// what passing means, for reports.
#include <string>
#include <vector>

#include "come/skeleton/humanml3d.hpp"
#include "eval/content_measures.hpp"

namespace come::eval {

struct ContentCheck {
    std::string name;     // "walk", "turn-left", "raise-right-hand", ...
    std::string meaning;  // what passing means, in one sentence
    bool (*passes)(const ContentMeasures& m);
};

// Every check, in a fixed order.
const std::vector<ContentCheck>& contentChecks();
// The check of that name; throws std::invalid_argument listing the known names.
const ContentCheck& contentCheck(const std::string& name);
bool isContentCheck(const std::string& name);

// The checks a real take of a Bandai Namco content label must pass ("walk-turn-left" -> walk,
// turn-left; "bye" -> wave-right-hand); empty for a label without checks.
std::vector<std::string> checksOfContent(const std::string& content);

// True when the clip passes every named check (names must be known).
bool passesChecks(const ContentMeasures& m, const std::vector<std::string>& checks);

}  // namespace come::eval
