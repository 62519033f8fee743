// SATO's synonym table (`come eval --synonyms`): swaps keep case, punctuation and the words the
// table does not know; a caption always becomes the same sentence; the shipped table swaps
// training-caption words for words no training caption uses; hostile tables name the field.
#include "eval/synonym_perturbation.hpp"

#include <gtest/gtest.h>

#include "come/skeleton/captions.hpp"
#include "eval/suite_vocabulary.hpp"
#include "support/expect_error.hpp"
#include "support/shared_dir.hpp"
#include "text/word_vocabulary.hpp"

namespace {

using come::eval::SynonymTable;

SynonymTable table(const std::string& synonyms) {
    return SynonymTable::parse(
        R"({"format": "come-synonyms", "version": 1, "synonyms": )" + synonyms + "}", "t.json");
}

const SynonymTable& shipped() {
    static const SynonymTable t =
        SynonymTable::read(come::test::sourceDir() / "assets/eval/synonyms.json");
    return t;
}

TEST(SynonymPerturbation, SwapsWholeWordsKeepingCaseAndPunctuation) {
    const SynonymTable t = table(R"({"person": ["individual"], "walks": ["strolls"]})");
    EXPECT_EQ(t.perturb("A person walks forward."), "A individual strolls forward.");
    EXPECT_EQ(t.perturb("Person walks, then walks again!"),
              "Individual strolls, then strolls again!");
    // Only whole words: "walkshop" and "persons" are other words.
    EXPECT_EQ(t.perturb("persons at the walkshop"), "persons at the walkshop");
    EXPECT_EQ(t.perturb(""), "");
    EXPECT_EQ(t.swappableWords("A person walks, a person waits."), 3u);
}

TEST(SynonymPerturbation, ChoiceIsFixedPerCaptionAndUsesEveryReplacement) {
    const SynonymTable t = table(R"({"walks": ["strolls", "paces", "treads"]})");
    std::set<std::string> seen;
    for (int i = 0; i < 60; ++i) {
        const std::string caption = "Someone walks " + std::to_string(i) + " steps.";
        const std::string once = t.perturb(caption);
        EXPECT_EQ(once, t.perturb(caption));
        EXPECT_EQ(once.find("walks"), std::string::npos) << once;
        seen.insert(once.substr(8, once.find(' ', 8) - 8));
    }
    EXPECT_EQ(seen, (std::set<std::string>{"strolls", "paces", "treads"}));
}

TEST(SynonymPerturbation, CoverageCountsCaptionsAndWords) {
    const SynonymTable t = table(R"({"walks": ["strolls"]})");
    const auto c = come::eval::perturbationCoverage(
        t, {"A person walks.", "A person waves.", "Walks and walks"});
    EXPECT_EQ(c.captions, 3u);
    EXPECT_EQ(c.changedCaptions, 2u);
    EXPECT_EQ(c.words, 9u);
    EXPECT_EQ(c.swappedWords, 3u);
}

TEST(SynonymPerturbation, ShippedTableSwapsTrainingWordsForUnseenOnes) {
    const come::CaptionTable captions =
        come::readCaptionTable(come::test::sourceDir() / "assets/captions/bandai.json");
    const std::set<std::string> training = come::eval::trainingWordKeys(captions);
    ASSERT_GE(shipped().entries().size(), 50u);
    for (const auto& [word, replacements] : shipped().entries()) {
        EXPECT_TRUE(training.count(come::text::WordVocabulary::normalizeWord(word)))
            << "'" << word << "' is not a training-caption word";
        for (const auto& r : replacements)
            EXPECT_FALSE(training.count(come::text::WordVocabulary::normalizeWord(r)))
                << "'" << word << "' -> '" << r << "' is a training-caption word";
    }
    // The table reaches most captions: a composed caption's subject, verb or manner.
    const std::string caption = "A tired person walks forward slowly.";
    EXPECT_EQ(shipped().swappableWords(caption), 5u);
    EXPECT_NE(shipped().perturb(caption), caption);
}

TEST(SynonymPerturbation, HostileTablesNameTheField) {
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"[]", "must be a JSON object"},
        {R"({"format": "x", "version": 1, "synonyms": {"a": ["b"]}})", "field format"},
        {R"({"format": "come-synonyms", "version": 3, "synonyms": {"a": ["b"]}})", "field version"},
        {R"({"format": "come-synonyms", "version": 1})", "field synonyms: missing"},
        {R"({"format": "come-synonyms", "version": 1, "synonyms": {}})", "field synonyms"},
        {R"({"format": "come-synonyms", "version": 1, "x": 1, "synonyms": {"a": ["b"]}})",
         "field x: unknown field"},
        {R"({"format": "come-synonyms", "version": 1, "synonyms": {"Walks": ["b"]}})",
         "field synonyms.Walks: a key must be one lowercase word"},
        {R"({"format": "come-synonyms", "version": 1, "synonyms": {"walks": []}})",
         "field synonyms.walks: must be an array"},
        {R"({"format": "come-synonyms", "version": 1, "synonyms": {"walks": [3]}})",
         "field synonyms.walks[0]: must be a string"},
        {R"({"format": "come-synonyms", "version": 1, "synonyms": {"walks": ["walks"]}})",
         "field synonyms.walks[0]: replaces the word with itself"},
        {R"({"format": "come-synonyms", "version": 1, "synonyms": {"walks": ["strolls!"]}})",
         "field synonyms.walks[0]: must begin and end with a letter"},
        {R"({"format": "come-synonyms", "version": 1, "synonyms": {"walks": ["st,rolls"]}})",
         "field synonyms.walks[0]: only lowercase letters"},
        {R"({"format": "come-synonyms", "version": 1, "synonyms": {"walks": ["runs"], "runs": ["races"]}})",
         "field synonyms.walks[0]: 'runs' is itself a key"},
        {R"({"format": "come-synonyms", "version": 1, "synonyms": {"a": ["b"], "a": ["c"]}})",
         "duplicate"},
    };
    for (const auto& [text, needle] : cases)
        come::test::expectThrowNaming([&] { SynonymTable::parse(text, "t.json"); }, needle);
    come::test::expectThrowNaming([] { SynonymTable::read("/nonexistent/synonyms.json"); },
                                  "/nonexistent/synonyms.json");
}

}  // namespace
