#pragma once
// Generates every prompt of a suite over several seeds with a model and runs the prompt's
// content checks on each clip. One generation request per prompt (its samples are the seeds),
// so `come generate --prompt P --seed S --samples N` reproduces exactly the clips judged here.
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "eval/content_measures.hpp"
#include "eval/prompt_suite.hpp"
#include "eval/real_content_rates.hpp"
#include "runtime/generator.hpp"

namespace come::eval {

struct PromptEvaluationOptions {
    int seeds = 4;      // samples per prompt
    uint64_t seed = 1;  // the request's seed
    float cfgScale = 2.5f;
    int steps = 10;
    SamplerChoice sampler = kDefaultSampler;
};

struct PromptOutcome {
    SuitePrompt prompt;
    PassCount all;                            // clips passing every check of the prompt
    std::map<std::string, PassCount> checks;  // per check
    std::vector<std::string> unknownWords;    // words the model's text encoder does not know
    std::vector<ContentMeasures> clips;
};

// `onClips(done, total)` after each prompt.
std::vector<PromptOutcome> evaluatePrompts(
    const Generator& generator, const PromptSuite& suite, const PromptEvaluationOptions& options,
    const std::function<void(int64_t done, int64_t total, const std::string& prompt)>& onClips =
        {});

}  // namespace come::eval
