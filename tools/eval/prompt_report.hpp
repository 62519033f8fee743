#pragma once
// The report of `come eval-prompts`: per content, the rate at which generated clips pass the
// content's checks for in-vocabulary, paraphrased and unseen-combination prompts, next to real
// takes' rate; contents whose in-vocabulary rate is more than 20 points below real motion's
// are "not known". Markdown for people, JSON for tools.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "eval/prompt_evaluation.hpp"
#include "eval/real_content_rates.hpp"

namespace come::eval {

inline constexpr double kNotKnownGap = 0.20;
inline constexpr int kMinReferenceTakes = 5;

struct ContentRow {
    std::string content;
    std::vector<std::string> checks;   // the content's checks on real takes
    std::optional<PassCount> real;     // real takes of the split (when a dataset was given)
    std::optional<PassCount> realAll;  // every real take (all.txt), where the split is not "all"
    std::optional<PassCount> kinds[kPromptKinds];  // generated clips, by prompt kind
    // What the generated clips are compared with: the split's takes when it holds at least
    // kMinReferenceTakes of the content, else every take (rare contents have no test take).
    std::optional<PassCount> reference() const;
    // "known", "not known" (in-vocabulary more than 20 points below the reference), or "-".
    std::string status() const;
};

// One row per content of the suite (suite order), and real-only contents after them.
std::vector<ContentRow> contentRows(const std::vector<PromptOutcome>& outcomes,
                                    const RealContentRates* real,
                                    const RealContentRates* realAll = nullptr);

struct PromptReportInfo {
    std::string model, suite, dataset, split;
    int seeds = 0;
    uint64_t seed = 0;
    double seconds = 0;  // wall time
};

std::string promptReportMarkdown(const PromptReportInfo& info, const std::vector<ContentRow>& rows,
                                 const std::vector<PromptOutcome>& outcomes,
                                 const RealContentRates* real,
                                 const RealContentRates* realAll = nullptr);
nlohmann::json promptReportJson(const PromptReportInfo& info, const std::vector<ContentRow>& rows,
                                const std::vector<PromptOutcome>& outcomes,
                                const RealContentRates* real,
                                const RealContentRates* realAll = nullptr);

}  // namespace come::eval
