// The prompt suite of `come eval-prompts`: the shipped suite parses and its paraphrases avoid
// the training captions' words (checked against the caption table); hostile suite files are
// refused with an error naming the field. prompt_suite_captured_test.cpp checks its unseen
// combinations against the Bandai archives.
#include "eval/prompt_suite.hpp"

#include <gtest/gtest.h>

#include <map>

#include "come/skeleton/captions.hpp"
#include "eval/content_checks.hpp"
#include "eval/suite_vocabulary.hpp"
#include "support/bandai_contents.hpp"
#include "support/shared_dir.hpp"

namespace {

using come::eval::PromptKind;

const come::eval::PromptSuite& shippedSuite() {
    static const come::eval::PromptSuite suite =
        come::eval::readPromptSuite(come::test::sourceDir() / "assets/eval/prompt_suite.json");
    return suite;
}

const come::CaptionTable& captions() {
    static const come::CaptionTable table =
        come::readCaptionTable(come::test::sourceDir() / "assets/captions/bandai.json");
    return table;
}

std::string minimal(const std::string& prompt) {
    return R"({"format": "come-prompt-suite", "version": 1, "prompts": [)" + prompt + "]}";
}

const char* kWalk =
    R"({"text": "A person walks forward.", "kind": "in-vocabulary", "content": "walk", "checks": ["walk"]})";

TEST(PromptSuite, ShippedSuiteCoversEveryClaimedContent) {
    const auto& suite = shippedSuite();
    std::map<std::string, std::map<PromptKind, int>> counts;
    int paraphrases = 0;
    for (const auto& p : suite.prompts) {
        ++counts[p.content][p.kind];
        paraphrases += p.kind == PromptKind::kParaphrase;
        // Each prompt asks for its content's checks.
        EXPECT_EQ(p.checks, come::eval::checksOfContent(p.content)) << p.text;
    }
    EXPECT_GE(paraphrases, 40);
    // Every content the model card claims (dance once, for its two labels).
    for (const std::string& content : come::test::bandaiContents()) {
        if (content == "dance-long") continue;  // one suite content for both dance labels
        EXPECT_GE(counts[content][PromptKind::kInVocabulary], 1) << content;
        EXPECT_GE(counts[content][PromptKind::kParaphrase], 2) << content;
        // Walks and runs were captured in every style: no unseen combination exists for them.
        const bool everyStyle = content == "walk" || content == "run";
        EXPECT_EQ(counts[content][PromptKind::kUnseenCombination] >= 1, !everyStyle) << content;
    }
}

TEST(PromptSuite, ParaphrasesAvoidTheTrainingWords) {
    const auto problems = come::eval::suiteVocabularyProblems(shippedSuite(), captions());
    for (const auto& p : problems) ADD_FAILURE() << p;
    // The training words are the caption table's, stemmed as the default text encoder does.
    const auto words = come::eval::trainingWordKeys(captions());
    EXPECT_TRUE(words.count("walk"));
    EXPECT_TRUE(words.count("rais"));  // raises
    EXPECT_FALSE(words.count("stroll"));
}

TEST(PromptSuite, VocabularyRulesCatchTrainingWordsAndUnknownWords) {
    come::eval::PromptSuite suite;
    suite.sharedWords = {"left"};
    auto add = [&](const std::string& text, PromptKind kind, const std::string& style = "") {
        come::eval::SuitePrompt p;
        p.text = text;
        p.kind = kind;
        p.content = "walk";
        p.checks = {"walk"};
        p.style = style;
        suite.prompts.push_back(p);
    };
    add("Someone strolls happily to the left.", PromptKind::kParaphrase);  // "happily" is trained
    add("Someone walking along.", PromptKind::kParaphrase);                // walks -> walk
    add("A person walks to the left.", PromptKind::kParaphrase);           // only training words
    add("A person strolls forward.", PromptKind::kInVocabulary);           // "strolls" is new
    add("An elderly person walks forward slowly.", PromptKind::kUnseenCombination, "elderly");
    add("A pirate walks forward.", PromptKind::kUnseenCombination, "pirate");
    const auto problems = come::eval::suiteVocabularyProblems(suite, captions(), {{"walk", "old"}});
    const std::vector<std::string> expected = {
        "prompts[0] \"Someone strolls happily to the left.\": 'happily' occurs in the training",
        "prompts[1] \"Someone walking along.\": 'walking' occurs in the training",
        "prompts[2] \"A person walks to the left.\": 'person' occurs",
        "prompts[2] \"A person walks to the left.\": no word outside the training captions",
        "prompts[3] \"A person strolls forward.\": 'strolls' is not in the training captions",
        // old and elderly are worded alike ("an elderly person"), so walk x elderly was seen.
        "prompts[4] \"An elderly person walks forward slowly.\": 'walk' was captured in style "
        "'old', worded like 'elderly'",
        "prompts[5] \"A pirate walks forward.\": 'pirate' is not in the training captions",
        "prompts[5] \"A pirate walks forward.\": style 'pirate' is not a caption style"};
    for (const auto& e : expected) {
        bool found = false;
        for (const auto& p : problems) found = found || p.find(e) != std::string::npos;
        EXPECT_TRUE(found) << "missing problem: " << e;
    }
}

TEST(PromptSuite, HostileFilesNameTheField) {
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"[]", "must be a JSON object"},
        {R"({"format": "x", "version": 1, "prompts": []})", "field format"},
        {R"({"format": "come-prompt-suite", "version": 2, "prompts": []})", "field version"},
        {R"({"format": "come-prompt-suite", "version": 1})", "field prompts: missing"},
        {R"({"format": "come-prompt-suite", "version": 1, "prompts": []})", "field prompts"},
        {R"({"format": "come-prompt-suite", "version": 1, "extra": 1, "prompts": []})",
         "field extra: unknown field"},
        {R"({"format": "come-prompt-suite", "version": 1, "seconds": 60, "prompts": [)" +
             std::string(kWalk) + "]}",
         "field seconds"},
        {minimal("1"), "field prompts[0]: must be an object"},
        {minimal(R"({"kind": "in-vocabulary", "content": "walk", "checks": ["walk"]})"),
         "field prompts[0].text: missing"},
        {minimal(R"({"text": "", "kind": "in-vocabulary", "content": "walk", "checks": ["walk"]})"),
         "field prompts[0].text"},
        {minimal("{\"text\": \"a\\u0007b\", \"kind\": \"in-vocabulary\", \"content\": \"walk\", "
                 "\"checks\": [\"walk\"]}"),
         "field prompts[0].text: only printable ASCII"},
        {minimal(R"({"text": "a", "kind": "typo", "content": "walk", "checks": ["walk"]})"),
         "field prompts[0].kind"},
        {minimal(R"({"text": "a", "kind": "paraphrase", "content": "sit", "checks": ["walk"]})"),
         "field prompts[0].content: 'sit'"},
        {minimal(R"({"text": "a", "kind": "paraphrase", "content": "walk", "checks": []})"),
         "field prompts[0].checks"},
        {minimal(R"({"text": "a", "kind": "paraphrase", "content": "walk", "checks": ["wlak"]})"),
         "field prompts[0].checks[0]: unknown content check 'wlak'"},
        {minimal(
             R"({"text": "a", "kind": "paraphrase", "content": "walk", "checks": ["walk", "walk"]})"),
         "field prompts[0].checks[1]: duplicate check"},
        {minimal(
             R"({"text": "a", "kind": "unseen-combination", "content": "walk", "checks": ["walk"]})"),
         "field prompts[0].style: missing"},
        {minimal(
             R"({"text": "a", "kind": "paraphrase", "content": "walk", "checks": ["walk"], "style": "old"})"),
         "field prompts[0].style: only unseen-combination"},
        {minimal(
             R"({"text": "a", "kind": "paraphrase", "content": "walk", "checks": ["walk"], "seconds": "6"})"),
         "field prompts[0].seconds: must be a number"},
        {minimal(
             R"({"text": "a", "kind": "paraphrase", "content": "walk", "checks": ["walk"], "mood": 1})"),
         "field prompts[0].mood: unknown field"},
        {minimal(std::string(kWalk) + "," + kWalk), "field prompts[1].text: duplicate prompt"},
        {std::string(100000, '['), "nested deeper"},
        {R"({"format": "come-prompt-suite", "format": "x"})", "duplicate key"},
        {"{", "invalid JSON"},
    };
    for (const auto& [json, expected] : cases) {
        try {
            come::eval::parsePromptSuite(json, "suite.json");
            ADD_FAILURE() << "accepted: " << json.substr(0, 200);
        } catch (const std::runtime_error& e) {
            const std::string what = e.what();
            EXPECT_EQ(what.rfind("suite.json", 0), 0u) << what;
            EXPECT_NE(what.find(expected), std::string::npos)
                << "error \"" << what << "\" lacks \"" << expected << "\"";
        }
    }
    // A valid minimal suite parses, with the default length.
    const auto suite = come::eval::parsePromptSuite(minimal(kWalk), "suite.json");
    ASSERT_EQ(suite.prompts.size(), 1u);
    EXPECT_FLOAT_EQ(suite.prompts[0].seconds, 6.0f);
}

}  // namespace
