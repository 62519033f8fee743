// Caption tables: the shipped Bandai table covers every label with >= 4 distinct tagged sentences,
// and malformed tables name the offending field.
#include "come/skeleton/captions.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include <nlohmann/json.hpp>

#include "come/skeleton/atomic_file.hpp"
#include "support/bandai_contents.hpp"
#include "support/expect_error.hpp"
#include "support/shared_dir.hpp"

namespace {

std::string shippedText() {
    return come::readFileLimited(come::test::sourceDir() / "assets/captions/bandai.json", 4 << 20);
}

std::string errorAfter(const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json j = nlohmann::json::parse(shippedText());
    edit(j);
    try {
        come::parseCaptionTable(j.dump(), "edited.json");
    } catch (const std::runtime_error& e) {
        return e.what();
    }
    return "no error";
}

const std::vector<std::string>& kContents = come::test::bandaiContents();
const std::vector<std::string> kStyles = {
    "normal",   "happy",    "sad",       "angry",     "proud",   "not-confident", "masculinity",
    "feminine", "childish", "old",       "tired",     "active",  "musical",       "giant",
    "chimpira", "elderly",  "exhausted", "masculine", "youthful"};

TEST(Captions, EveryLabelPairHasFourDistinctTaggedSentences) {
    const come::CaptionTable table = come::parseCaptionTable(shippedText(), "bandai.json");
    for (const auto& content : kContents)
        for (const auto& style : kStyles)
            for (int variant : {0, 1, 7}) {
                const auto sentences = come::composeCaptions(table, content, style, variant);
                ASSERT_GE(sentences.size(), 4u) << content << " x " << style;
                EXPECT_EQ(std::set<std::string>(sentences.begin(), sentences.end()).size(),
                          sentences.size());
                for (const auto& s : sentences) {
                    EXPECT_TRUE(std::isupper(static_cast<unsigned char>(s[0]))) << s;
                    EXPECT_EQ(s.back(), '.') << s;
                    EXPECT_EQ(s.find("{"), std::string::npos) << s;
                    const std::string tags = come::posTags(table, s);
                    EXPECT_EQ(std::count(tags.begin(), tags.end(), '/'),
                              static_cast<long>(come::captionWords(s).size()));
                }
            }
}

TEST(Captions, StyleAndSideAreNamed) {
    const come::CaptionTable table = come::parseCaptionTable(shippedText(), "bandai.json");
    const auto old = come::composeCaptions(table, "raise-up-right-hand", "elderly");
    int mentionsAge = 0;
    for (const auto& s : old) {
        EXPECT_NE(s.find("right"), std::string::npos) << s;
        if (s.find("old") != std::string::npos || s.find("elderly") != std::string::npos)
            ++mentionsAge;
    }
    EXPECT_GE(mentionsAge, 2);
    // HumanML3D's line format, lemmatised tags.
    const std::string line = come::captionLine("A person walks forward.",
                                               come::posTags(table, "A person walks forward."));
    EXPECT_EQ(line, "A person walks forward.#a/DET person/NOUN walk/VERB forward/ADV#0.0#0.0");
}

TEST(Captions, UnknownLabelsAreErrors) {
    const come::CaptionTable table = come::parseCaptionTable(shippedText(), "bandai.json");
    EXPECT_THROW(come::composeCaptions(table, "juggle", "normal"), std::runtime_error);
    EXPECT_THROW(come::composeCaptions(table, "walk", "sleepy"), std::runtime_error);
    EXPECT_THROW(come::posTags(table, "A person juggles."), std::runtime_error);
}

TEST(Captions, MalformedTablesNameTheField) {
    using J = nlohmann::json;
    const auto has = [](const std::string& message, const std::string& part) {
        return message.find(part) != std::string::npos;
    };
    EXPECT_TRUE(has(errorAfter([](J& j) { j["extra"] = 1; }), "field extra: unknown field"));
    EXPECT_TRUE(has(errorAfter([](J& j) { j["contents"]["walk"].erase(0); }),
                    "field contents.walk: must hold 4..64"));
    EXPECT_TRUE(has(errorAfter([](J& j) { j["contents"]["walk"][1] = "{subject} walks."; }),
                    "field contents.walk[1]: needs {subject} and {manner}"));
    EXPECT_TRUE(has(errorAfter([](J& j) { j["contents"]["walk"][1] = "{subject} hops {manner}."; }),
                    "no entry for \"hops\""));
    EXPECT_TRUE(has(errorAfter([](J& j) { j["styles"]["old"]["subjects"] = "an old man"; }),
                    "field styles.old.subjects: must be an array"));
    EXPECT_TRUE(has(errorAfter([](J& j) { j["styles"]["old"]["tempo"] = J::array(); }),
                    "field styles.old.tempo: unknown field"));
    EXPECT_TRUE(has(errorAfter([](J& j) { j["lexicon"]["walks"] = "VRB"; }),
                    "field lexicon.walks: unknown POS tag"));
    EXPECT_TRUE(has(errorAfter([](J& j) { j["styles"]["old"]["manners"][0] = "Slowly#"; }),
                    "field styles.old.manners[0]"));
    EXPECT_TRUE(has(errorAfter([](J& j) { j.erase("lexicon"); }), "field lexicon: missing"));
    come::test::expectThrowNaming([] { come::parseCaptionTable("[1, 2", "broken.json"); },
                                  "broken.json");
}

// A plain JSON parse keeps the last of two equal keys, silently dropping the first.
TEST(Captions, DuplicateKeysAreErrors) {
    std::string text = shippedText();
    text.insert(text.rfind('}'), ", \"styles\": {}");
    try {
        come::parseCaptionTable(text, "dup.json");
        FAIL() << "a duplicate key was accepted";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("dup.json: duplicate key \"styles\""),
                  std::string::npos)
            << e.what();
    }
}

}  // namespace
