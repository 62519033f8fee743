// Caption augmentation (tools/train/caption_augmentation): variants swap only the table's words,
// keep the first letter's case and everything else, are fixed per (caption, k) and seed; draws
// keep the caption about 1 - probability of the time and are the same on every call. The
// shipped table (tools/train/configs/caption_synonyms.json) swaps words of the training captions
// for words no training caption, evaluation swap or prompt-suite prompt uses, so evaluations
// stay unseen. Bad configurations are refused naming the field.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <set>

#include "support/shared_dir.hpp"
#include "train/caption_augmentation.hpp"

namespace {

namespace fs = std::filesystem;
using come::train::CaptionAugmentationConfig;
using come::train::CaptionAugmenter;

CaptionAugmentationConfig smallConfig() {
    CaptionAugmentationConfig c;
    c.probability = 0.5;
    c.variants = 4;
    c.swapProbability = 0.7;
    c.synonyms = {{"person", {"figure", "grown-up"}}, {"walks", {"treads", "marches"}}};
    return c;
}

TEST(CaptionAugmentation, VariantsSwapOnlyTheTablesWords) {
    const CaptionAugmenter a(smallConfig(), 7);
    const std::string caption = "A person walks forward, then turns to the left.";
    std::set<std::string> seen;
    for (int k = 0; k < 4; ++k) {
        const std::string v = a.variant(caption, k);
        EXPECT_EQ(v, a.variant(caption, k));  // fixed
        EXPECT_NE(v, caption) << "at least one word is swapped";
        EXPECT_NE(v.find("forward, then turns to the left."), std::string::npos) << v;
        EXPECT_TRUE(std::regex_match(v, std::regex("A (person|figure|grown-up) "
                                                   "(walks|treads|marches) forward, .*")))
            << v;
        seen.insert(v);
    }
    EXPECT_GE(seen.size(), 2u);
    EXPECT_EQ(a.variant("Person walks.", 0).substr(0, 1),
              std::string(1, char(std::toupper(a.variant("Person walks.", 0)[0]))));
    EXPECT_EQ(a.variant("Someone bows.", 1), "Someone bows.");  // nothing to swap
    EXPECT_NE(CaptionAugmenter(smallConfig(), 8).variant(caption, 0) +
                  CaptionAugmenter(smallConfig(), 8).variant(caption, 1),
              a.variant(caption, 0) + a.variant(caption, 1));  // the seed matters
}

TEST(CaptionAugmentation, DrawsKeepTheCaptionAsOftenAsAsked) {
    const CaptionAugmenter a(smallConfig(), 11);
    const std::string caption = "A person walks forward.";
    int kept = 0;
    const int n = 4000;
    for (int i = 0; i < n; ++i) {
        const std::string c = a.pick(caption, i / 32, i % 32);
        EXPECT_EQ(c, a.pick(caption, i / 32, i % 32));
        kept += c == caption;
    }
    EXPECT_NEAR(double(kept) / n, 0.5, 0.04);
    CaptionAugmentationConfig off = smallConfig();
    off.probability = 0.0;
    EXPECT_EQ(CaptionAugmenter(off, 11).pick(caption, 3, 4), caption);
    EXPECT_EQ(a.pick("", 3, 4), "");  // a dropped condition stays dropped
}

std::set<std::string> wordsOf(const std::string& text) {
    std::set<std::string> out;
    const std::regex word("[a-z'-]+");
    std::string lower = text;
    for (char& c : lower) c = char(std::tolower(static_cast<unsigned char>(c)));
    for (auto it = std::sregex_iterator(lower.begin(), lower.end(), word);
         it != std::sregex_iterator(); ++it)
        out.insert(it->str());
    return out;
}

nlohmann::json readJson(const fs::path& p) {
    return nlohmann::json::parse(std::ifstream(p));
}

TEST(CaptionAugmentation, ShippedTableKeepsTheEvaluationsUnseen) {
    const fs::path root = come::test::sourceDir();
    const auto config = CaptionAugmentationConfig::fromJson(
        {{"probability", 0.5}, {"synonyms", "caption_synonyms.json"}}, "test",
        root / "tools/train/configs");
    ASSERT_GE(config.synonyms.size(), 60u);
    const auto lexicon = readJson(root / "assets/captions/bandai.json").at("lexicon");
    std::set<std::string> unseen;  // words the evaluations use
    for (const auto& [key, replacements] :
         readJson(root / "assets/eval/synonyms.json").at("synonyms").items())
        for (const auto& r : replacements) unseen.merge(wordsOf(r.get<std::string>()));
    for (const auto& p : readJson(root / "assets/eval/prompt_suite.json").at("prompts"))
        unseen.merge(wordsOf(p.at("text").get<std::string>()));
    const std::set<std::string> exact = {"left", "right", "hand", "hands", "arm", "arms", "leg",
                                         "legs", "foot",  "head", "both",  "one", "two"};
    for (const auto& [word, replacements] : config.synonyms) {
        EXPECT_TRUE(lexicon.contains(word)) << word << " is no training caption's word";
        EXPECT_FALSE(exact.count(word)) << word << " must stay exact";
        for (const auto& r : replacements) {
            bool anyNew = false;
            for (const auto& w : wordsOf(r)) {
                if (lexicon.contains(w)) continue;
                anyNew = true;
                EXPECT_FALSE(unseen.count(w))
                    << word << " -> " << r << ": '" << w << "' is in an evaluation";
            }
            EXPECT_TRUE(anyNew) << word << " -> " << r << " has no new word";
        }
    }
}

std::string configError(const nlohmann::json& j) {
    try {
        CaptionAugmentationConfig::fromJson(j, "stage.json", fs::temp_directory_path());
    } catch (const std::exception& e) {
        return e.what();
    }
    return "";
}

TEST(CaptionAugmentation, BadConfigurationsNameTheField) {
    const nlohmann::json table = {{"walks", {"treads"}}};
    EXPECT_NE(configError({{"probability", 2.0}, {"synonyms", table}}).find("probability"),
              std::string::npos);
    EXPECT_NE(configError({{"variants", 2.5}, {"synonyms", table}}).find("variants"),
              std::string::npos);
    EXPECT_NE(configError({{"probability", 0.5}}).find("synonyms"), std::string::npos);
    EXPECT_NE(configError({{"probability", 0.5}, {"extra", 1}, {"synonyms", table}}).find("extra"),
              std::string::npos);
    EXPECT_NE(configError({{"synonyms", {{"Walks", {"treads"}}}}}).find("synonyms.Walks"),
              std::string::npos);
    EXPECT_NE(configError({{"synonyms", {{"walks", nlohmann::json::array()}}}}).find("non-empty"),
              std::string::npos);
    EXPECT_NE(configError({{"synonyms", {{"walks", {1}}}}}).find("strings"), std::string::npos);
    EXPECT_NE(configError({{"synonyms", "missing-file.json"}}).find("missing-file.json"),
              std::string::npos);
    EXPECT_EQ(configError({{"probability", 0.5}, {"synonyms", table}}), "");
}

}  // namespace
