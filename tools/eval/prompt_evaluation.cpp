#include "eval/prompt_evaluation.hpp"

#include <stdexcept>

#include "eval/content_checks.hpp"

namespace come::eval {

std::vector<PromptOutcome> evaluatePrompts(
    const Generator& generator, const PromptSuite& suite, const PromptEvaluationOptions& options,
    const std::function<void(int64_t, int64_t, const std::string&)>& onClips) {
    if (options.seeds < 1 || options.seeds > generator.limits().maxBatch)
        throw std::invalid_argument("seeds must be in 1.." +
                                    std::to_string(generator.limits().maxBatch));
    const int64_t total = static_cast<int64_t>(suite.prompts.size()) * options.seeds;
    int64_t done = 0;
    std::vector<PromptOutcome> outcomes;
    for (const SuitePrompt& prompt : suite.prompts) {
        GenerationRequest request;
        request.prompts = {prompt.text};
        request.seconds = prompt.seconds;
        request.samplesPerPrompt = options.seeds;
        request.seed = options.seed;
        request.cfgScale = options.cfgScale;
        request.steps = options.steps;
        request.sampler = options.sampler;
        PromptOutcome outcome;
        outcome.prompt = prompt;
        outcome.unknownWords = generator.unknownWords(prompt.text);
        for (const GeneratedClip& clip : generator.generate(request)) {
            const ContentMeasures m = measureContent(clip.joints);
            const bool all = passesChecks(m, prompt.checks);
            outcome.all.passed += all ? 1 : 0;
            ++outcome.all.total;
            for (const auto& name : prompt.checks) {
                PassCount& c = outcome.checks[name];
                c.passed += contentCheck(name).passes(m) ? 1 : 0;
                ++c.total;
            }
            outcome.clips.push_back(m);
        }
        done += options.seeds;
        outcomes.push_back(std::move(outcome));
        if (onClips) onClips(done, total, prompt.text);
    }
    return outcomes;
}

}  // namespace come::eval
