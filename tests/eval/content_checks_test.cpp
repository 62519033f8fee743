// The content checks on real Bandai Namco takes, imported through the dataset importer as the
// training data is: every check passes on takes of its content and fails on takes of clearly
// different contents. Takes are extracted once from ../shared's archives into the build tree.
#include "eval/content_checks.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <set>

#include "come/skeleton/bandai_import.hpp"
#include "come/skeleton/dataset.hpp"
#include "eval/real_content_rates.hpp"
#include "support/bandai_contents.hpp"
#include "support/shared_dir.hpp"

namespace fs = std::filesystem;

namespace {

// One or two takes per content the default model claims, of styles whose takes pass (the
// feminine and elderly raises and waves stay below the head, so they are left out here; the
// card reports the rates over all takes).
const char* kDataset1Takes[] = {
    "walk_normal_001",       "run_active_001",       "dash_active_001",
    "walk-back_active_001",  "walk-left_normal_001", "walk-right_normal_001",
    "bow_normal_001",        "bow_active_001",       "bye_active_001",
    "byebye_active_001",     "guide_active_001",     "respond_normal_001",
    "call_normal_002",       "punch_normal_001",     "punch_normal_002",
    "kick_normal_001",       "slash_normal_001",     "slash_normal_002",
    "dance-short_normal_001"};
const char* kDataset2Takes[] = {"walk_normal_001",
                                "walk-turn-left_normal_001",
                                "walk-turn-right_normal_001",
                                "run_normal_001",
                                "wave-both-hands_normal_001",
                                "wave-left-hand_normal_001",
                                "wave-right-hand_normal_001",
                                "raise-up-both-hands_normal_047",
                                "raise-up-left-hand_normal_044",
                                "raise-up-right-hand_normal_025"};

std::string quoted(const std::string& s) {
    return "'" + s + "'";
}

// Extracts the takes (with the cfg label files) once per build tree; the rename makes parallel
// test processes safe.
fs::path extractedTakes(const fs::path& archives) {
    const fs::path dir = come::test::binaryDir() / "test-data/content-checks-v2";
    if (fs::exists(dir / "stamp")) return dir;
    const fs::path tmp =
        come::test::binaryDir() / ("test-data/.content-checks-" + std::to_string(::getpid()));
    fs::remove_all(tmp);
    fs::create_directories(tmp);
    for (int dataset : {1, 2}) {
        std::string command = "tar -xJf " +
                              quoted((archives / ("bandai-namco-motion-dataset-" +
                                                  std::to_string(dataset) + ".tar.xz"))
                                         .string()) +
                              " -C " + quoted(tmp.string()) + " --wildcards '*/cfg/*'";
        const std::string prefix = "dataset-" + std::to_string(dataset) + "_";
        if (dataset == 1)
            for (const char* take : kDataset1Takes)
                command += " " + quoted("*/data/" + prefix + take + ".*");
        else
            for (const char* take : kDataset2Takes)
                command += " " + quoted("*/data/" + prefix + take + ".*");
        if (std::system(command.c_str()) != 0)
            throw std::runtime_error("extracting the Bandai takes failed: " + command);
    }
    std::ofstream(tmp / "stamp") << "content checks\n";
    std::error_code ec;
    fs::rename(tmp, dir, ec);
    if (ec) fs::remove_all(tmp);  // another process won the race
    return dir;
}

struct Take {
    std::string id, content;
    come::eval::ContentMeasures measures;
};

// The takes imported (no mirrors, all in one split) and measured on their evaluation windows.
const std::vector<Take>& takes(const fs::path& archives) {
    static std::vector<Take> cached;
    if (!cached.empty()) return cached;
    come::BandaiImportOptions options;
    options.input = extractedTakes(archives);
    options.output = come::test::scratchDir("content-checks-import") / "dataset";
    options.rigMap = come::test::sourceDir() / "assets/rigs/bandai.json";
    options.captions = come::test::sourceDir() / "assets/captions/bandai.json";
    options.jobs = 2;
    options.valFraction = 0.0;
    options.testFraction = 0.0;
    options.mirror = false;
    options.progress = false;
    come::importBandai(options);
    for (const auto& item : come::loadMotionDataset(options.output, "train").items)
        cached.push_back({item.name, item.content,
                          come::eval::measureContent(come::eval::evaluationJoints(item))});
    return cached;
}

#define REQUIRE_TAKES(var)                                                                   \
    COME_REQUIRE_SHARED(archives, "data/bandai-namco/bandai-namco-motion-dataset-2.tar.xz"); \
    const std::vector<Take>& var = takes(archives.parent_path())

// Pairs (check, content) where a check passes on takes of another content by design: the
// card's calibration table lists them. A walk while drifting or turning is still a walk; a wave
// above the head raises the hand; the slash raises both hands and swings them; the fighting
// takes throw fists, kick and turn.
const std::set<std::pair<std::string, std::string>> kOverlaps = {
    {"walk", "walk-left"},
    {"walk", "walk-right"},
    {"walk", "walk-turn-left"},
    {"walk", "walk-turn-right"},
    {"raise-right-hand", "bye"},
    {"raise-right-hand", "wave-right-hand"},
    {"raise-left-hand", "wave-left-hand"},
    {"raise-both-hands", "byebye"},
    {"raise-both-hands", "wave-both-hands"},
    {"raise-both-hands", "slash"},
    {"wave-right-hand", "slash"},
    {"wave-left-hand", "slash"},
    {"wave-both-hands", "slash"},
    {"turn-left", "kick"},
    {"turn-left", "slash"},
    {"wave-both-hands", "kick"},
    {"wave-both-hands", "punch"},
    {"wave-left-hand", "punch"},
    {"punch", "kick"},
    {"dance", "kick"},
    {"dance", "punch"},
};

std::string describe(const Take& t) {
    std::string s = t.id + ":";
    for (const auto& [name, value] : come::eval::measureColumns(t.measures))
        s += " " + name + "=" + std::to_string(value);
    return s;
}

TEST(ContentChecks, EveryClaimedContentHasChecks) {
    for (const std::string& content : come::test::bandaiContents())
        EXPECT_FALSE(come::eval::checksOfContent(content).empty()) << content;
    EXPECT_TRUE(come::eval::checksOfContent("sit").empty());
    EXPECT_THROW(come::eval::contentCheck("wlak"), std::invalid_argument);
}

TEST(ContentChecks, PassOnRealTakesOfTheirContent) {
    REQUIRE_TAKES(all);
    std::map<std::string, std::pair<int, int>> byContent;  // passed, total
    for (const Take& t : all) {
        const bool pass =
            come::eval::passesChecks(t.measures, come::eval::checksOfContent(t.content));
        auto& [passed, total] = byContent[t.content];
        passed += pass;
        ++total;
        // The dance take is cut into windows, some of them a pause: judged as a whole below.
        if (t.content != "dance-short") {
            EXPECT_TRUE(pass) << describe(t);
        }
    }
    EXPECT_EQ(byContent.size(), 24u);  // every content of the datasets but the missing dance-long
    const auto [dancePassed, danceWindows] = byContent["dance-short"];
    EXPECT_GE(danceWindows, 5);
    EXPECT_GE(dancePassed, danceWindows - 1);
}

TEST(ContentChecks, FailOnRealTakesOfClearlyDifferentContents) {
    REQUIRE_TAKES(all);
    int contrasts = 0;
    for (const auto& check : come::eval::contentChecks())
        for (const Take& t : all) {
            const auto own = come::eval::checksOfContent(t.content);
            if (std::find(own.begin(), own.end(), check.name) != own.end()) continue;
            if (kOverlaps.count({check.name, t.content})) continue;
            // "respond" raises the left hand, as raise-up-left-hand does.
            if (check.name == "raise-left-hand" && t.content == "respond") continue;
            // A dance holds raises, waves, leans, steps, kicks and down-swings: only the checks
            // of straight travel and of calls must fail on it.
            if (t.content == "dance-short" &&
                !(check.name == "run" || check.name == "walk-back" || check.name == "walk-left" ||
                  check.name == "walk-right" || check.name == "turn-right" || check.name == "call"))
                continue;
            ++contrasts;
            EXPECT_FALSE(check.passes(t.measures)) << check.name << " passes on " << describe(t);
        }
    EXPECT_GT(contrasts, 500);
}

TEST(ContentChecks, SpecificContrasts) {
    REQUIRE_TAKES(all);
    auto find = [&](const std::string& content) -> const Take& {
        for (const Take& t : all)
            if (t.content == content) return t;
        throw std::runtime_error("no take of " + content);
    };
    using come::eval::contentCheck;
    // The examples: a walk check fails on a bow, a run is faster than a walk, a bow is
    // not a walk, a left turn is not a right one, the right hand is not the left one.
    EXPECT_FALSE(contentCheck("walk").passes(find("bow").measures));
    EXPECT_FALSE(contentCheck("walk").passes(find("run").measures));
    EXPECT_FALSE(contentCheck("run").passes(find("walk").measures));
    EXPECT_FALSE(contentCheck("bow").passes(find("walk").measures));
    EXPECT_FALSE(contentCheck("turn-right").passes(find("walk-turn-left").measures));
    EXPECT_FALSE(contentCheck("raise-left-hand").passes(find("raise-up-right-hand").measures));
    EXPECT_FALSE(contentCheck("raise-right-hand").passes(find("raise-up-both-hands").measures));
    EXPECT_FALSE(contentCheck("wave-right-hand").passes(find("raise-up-right-hand").measures));
    EXPECT_FALSE(contentCheck("kick").passes(find("punch").measures));
    EXPECT_FALSE(contentCheck("slash").passes(find("raise-up-both-hands").measures));
}

TEST(ContentMeasures, RefusesEmptyAndNonFiniteClips) {
    EXPECT_THROW(come::eval::measureContent(come::JointClip(1)), std::invalid_argument);
    come::JointClip clip(3);
    clip.at(1, come::kHead).y = std::nanf("");
    EXPECT_THROW(come::eval::measureContent(clip), std::invalid_argument);
}

}  // namespace
