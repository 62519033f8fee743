// Caption augmentation (tools/train/caption_augmentation): variants swap only the table's words,
// keep the first letter's case and everything else, are fixed per (caption, k) and seed; draws
// keep the caption about 1 - probability of the time and are the same on every call. The
// shipped tables (tools/train/configs/caption_synonyms.json, words, and caption_phrases.json,
// phrases of the content templates) swap training captions' words for words no training
// caption, evaluation swap or prompt-suite prompt uses, keeping every side and body part, so
// evaluations stay unseen. Phrases swap as a whole, the longest first; several sources merge.
// Bad configurations are refused naming the field.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <set>
#include <vector>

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

TEST(CaptionAugmentation, PhrasesSwapAsAWholeTheLongestFirst) {
    CaptionAugmentationConfig c = smallConfig();
    c.swapProbability = 1.0;
    c.synonyms = {{"walks", {"treads"}},
                  {"walks backwards", {"backpedals"}},
                  {"raises the right hand", {"shoots the right hand up"}}};
    const CaptionAugmenter a(c, 3);
    EXPECT_EQ(a.variant("A person walks backwards, then walks forward.", 0),
              "A person backpedals, then treads forward.");
    EXPECT_EQ(a.variant("Walks backwards.", 1), "Backpedals.");
    // A phrase's words must be joined by single spaces: across a comma each word stands alone.
    EXPECT_EQ(a.variant("Someone walks, backwards.", 2), "Someone treads, backwards.");
    EXPECT_EQ(a.variant("Someone raises the right hand calmly.", 0),
              "Someone shoots the right hand up calmly.");
    EXPECT_EQ(a.variant("Someone raises the right  hand.", 0), "Someone raises the right  hand.");
}

TEST(CaptionAugmentation, SourcesMerge) {
    const auto config = CaptionAugmentationConfig::fromJson(
        {{"synonyms",
          nlohmann::json::array(
              {nlohmann::json{{"walks", {"treads"}}},
               nlohmann::json{{"walks", {"marches"}}, {"walks backwards", {"backpedals"}}}})}},
        "test", fs::temp_directory_path());
    EXPECT_EQ(config.synonyms.at("walks"), (std::vector<std::string>{"treads", "marches"}));
    EXPECT_EQ(config.synonyms.at("walks backwards"), std::vector<std::string>{"backpedals"});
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

// The words of `text`, lowercase, in order (repeats kept).
std::vector<std::string> wordListOf(const std::string& text) {
    std::vector<std::string> out;
    const std::regex word("[a-z'-]+");
    std::string lower = text;
    for (char& c : lower) c = char(std::tolower(static_cast<unsigned char>(c)));
    for (auto it = std::sregex_iterator(lower.begin(), lower.end(), word);
         it != std::sregex_iterator(); ++it)
        out.push_back(it->str());
    return out;
}

std::set<std::string> wordsOf(const std::string& text) {
    const std::vector<std::string> list = wordListOf(text);
    return {list.begin(), list.end()};
}

nlohmann::json readJson(const fs::path& p) {
    return nlohmann::json::parse(std::ifstream(p));
}

TEST(CaptionAugmentation, ShippedTablesKeepTheEvaluationsUnseen) {
    const fs::path root = come::test::sourceDir();
    const auto captions = readJson(root / "assets/captions/bandai.json");
    const auto& lexicon = captions.at("lexicon");
    std::string templates;  // every content template, lowercase, placeholders as spaces
    for (const auto& [content, list] : captions.at("contents").items())
        for (const auto& t : list)
            templates +=
                " " +
                std::regex_replace(t.get<std::string>(), std::regex("\\{[a-z]+\\}|[.,]"), " ") +
                " ";
    // Each document in a local: a range-for over a member of a temporary reads freed memory.
    const auto swaps = readJson(root / "assets/eval/synonyms.json");
    const auto suite = readJson(root / "assets/eval/prompt_suite.json");
    std::set<std::string> unseen;  // words the evaluations use
    for (const auto& [key, replacements] : swaps.at("synonyms").items())
        for (const auto& r : replacements) unseen.merge(wordsOf(r.get<std::string>()));
    for (const auto& p : suite.at("prompts"))
        unseen.merge(wordsOf(p.at("text").get<std::string>()));
    ASSERT_GE(unseen.size(), 300u);
    const std::set<std::string> exact = {"left", "right", "hand", "hands", "arm", "arms", "leg",
                                         "legs", "foot",  "head", "both",  "one", "two"};
    const auto exactWords = [&](const std::string& text) {  // as a multiset
        std::multiset<std::string> out;
        for (const std::string& w : wordListOf(text))
            if (exact.count(w)) out.insert(w);
        return out;
    };
    for (const char* file : {"caption_synonyms.json", "caption_phrases.json"}) {
        SCOPED_TRACE(file);
        const auto config = CaptionAugmentationConfig::fromJson(
            {{"probability", 0.5}, {"synonyms", file}}, "test", root / "tools/train/configs");
        ASSERT_GE(config.synonyms.size(), 60u);
        for (const auto& [key, replacements] : config.synonyms) {
            for (const auto& w : wordsOf(key))
                EXPECT_TRUE(lexicon.contains(w)) << key << ": " << w << " is no caption's word";
            if (key.find(' ') != std::string::npos) {
                EXPECT_NE(templates.find(" " + key + " "), std::string::npos)
                    << key << " is in no content template";
            }
            for (const auto& r : replacements) {
                bool anyNew = false;
                for (const auto& w : wordsOf(r)) {
                    if (lexicon.contains(w)) continue;
                    anyNew = true;
                    EXPECT_FALSE(unseen.count(w))
                        << key << " -> " << r << ": '" << w << "' is in an evaluation";
                }
                EXPECT_TRUE(anyNew) << key << " -> " << r << " has no new word";
                EXPECT_EQ(exactWords(r), exactWords(key))
                    << key << " -> " << r << " changes a side or body part";
            }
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
    EXPECT_NE(configError({{"synonyms", nlohmann::json::array()}}).find("empty list"),
              std::string::npos);
    EXPECT_NE(
        configError({{"synonyms", {{"walks  back", {"backs"}}}}}).find("synonyms.walks  back"),
        std::string::npos);
    EXPECT_NE(configError({{"synonyms", {{"walks", {std::string(129, 'a')}}}}}).find("128 bytes"),
              std::string::npos);
    EXPECT_EQ(configError({{"probability", 0.5}, {"synonyms", table}}), "");
}

}  // namespace
