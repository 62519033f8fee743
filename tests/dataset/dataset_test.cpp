// The HumanML3D-format reader on hand-made folders (sub-clips, M ids, bad lines), the crop rules
// and the split by take.
#include "come/skeleton/dataset.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <set>

#include "come/skeleton/dataset_split.hpp"
#include "come/skeleton/npy.hpp"
#include "support/shared_dir.hpp"

namespace fs = std::filesystem;

namespace {

void write(const fs::path& path, const std::string& text) {
    fs::create_directories(path.parent_path());
    std::ofstream(path) << text;
}

// A clip whose column 3 (root height) holds the frame index, so slices can be checked.
void writeMotion(const fs::path& dir, const std::string& id, int frames) {
    come::FeatureClip clip(frames);
    for (int f = 0; f < frames; ++f) clip.frame(f)[3] = static_cast<float>(f);
    come::writeFeatureClip(dir / "new_joint_vecs" / (id + ".npy"), clip);
}

std::string errorOf(const std::function<void()>& fn) {
    try {
        fn();
    } catch (const std::exception& e) {
        return e.what();
    }
    return "no error";
}

fs::path handMadeFolder() {
    const fs::path dir = come::test::scratchDir("humanml3d");
    writeMotion(dir, "000001", 120);
    writeMotion(dir, "M000001", 120);
    writeMotion(dir, "000002", 300);
    writeMotion(dir, "000003", 30);  // too short as a whole
    write(dir / "texts/000001.txt",
          "a man walks forward.#a/DET man/NOUN walk/VERB forward/ADV#0.0#0.0\n"
          "a man waves.#a/DET man/NOUN wave/VERB#1.0#3.5\n"
          "a man nods.#a/DET man/NOUN nod/VERB#nan#nan\n"
          "a man hops briefly.#a/DET man/NOUN hop/VERB#0.5#1.0\n");  // 10 frames: skipped
    write(dir / "texts/M000001.txt",
          "a man walks forward.#a/DET man/NOUN walk/VERB forward/ADV#0.0#0.0\n");
    write(dir / "texts/000002.txt", "\na person dances.#a/DET person/NOUN dance/VERB#0.0#0.0\n\n");
    write(dir / "texts/000003.txt", "a person sits.#a/DET person/NOUN sit/VERB#0.0#0.0\n");
    write(dir / "train.txt", "000001\nM000001\n000002\n000003\n000404\n");
    write(dir / "labels.tsv", "id\tcontent\tstyle\n000001\twalk\tnormal\n000002\tdance\thappy\n");
    return dir;
}

TEST(Dataset, ReadsAHumanML3DStyleFolder) {
    const fs::path dir = handMadeFolder();
    const come::MotionDataset data = come::loadMotionDataset(dir, "train");
    std::map<std::string, const come::DatasetItem*> byName;
    for (const auto& item : data.items) byName[item.name] = &item;
    ASSERT_EQ(byName.size(), 4u);  // 000001, 000001#2, M000001, 000002
    const auto& whole = *byName.at("000001");
    EXPECT_EQ(whole.texts.size(), 2u);  // 0#0 and nan#nan lines
    EXPECT_EQ(whole.frames(), 120);
    EXPECT_EQ(whole.content, "walk");
    EXPECT_FALSE(whole.mirrored);
    const auto& sub = *byName.at("000001#2");
    EXPECT_EQ(sub.startFrame, 20);
    EXPECT_EQ(sub.endFrame, 70);
    ASSERT_EQ(sub.texts.size(), 1u);
    EXPECT_EQ(sub.texts[0].caption, "a man waves.");
    EXPECT_EQ(sub.features.frames, 50);
    EXPECT_EQ(sub.features.frame(0)[3], 20.0f);  // the slice starts at frame 20
    const auto& mirrored = *byName.at("M000001");
    EXPECT_TRUE(mirrored.mirrored);
    EXPECT_EQ(mirrored.content, "walk");            // from its source id's label
    EXPECT_EQ(byName.at("000002")->frames(), 300);  // kept; cropped at load time
    EXPECT_EQ(byName.at("000002")->texts[0].tokens.size(), 3u);
    // Warnings for the missing id, the short clip and the short sub-clip.
    EXPECT_EQ(data.warnings.size(), 3u);
    come::DatasetOptions humanml;
    humanml.dropLonger = true;
    EXPECT_EQ(come::loadMotionDataset(dir, "train", humanml).items.size(), 3u);
}

TEST(Dataset, MalformedFilesNameFileAndLine) {
    const fs::path dir = handMadeFolder();
    write(dir / "texts/000002.txt",
          "a person dances.#a/DET person/NOUN dance/VERB#0.0#0.0\na person dances.#0.0#0.0\n");
    const std::string e1 = errorOf([&] { come::loadMotionDataset(dir, "train"); });
    EXPECT_NE(e1.find("000002.txt:2:"), std::string::npos) << e1;
    EXPECT_NE(errorOf([] {
                  come::parseTexts("ok#a/DET#0#0\nx#a/DET b#0#0\n", "t.txt");
              }).find("t.txt:2: token \"b\" is not word/POS"),
              std::string::npos);
    EXPECT_NE(errorOf([] { come::parseTexts("x#a/DET#abc#0\n", "t.txt"); }).find("t.txt:1: time"),
              std::string::npos);
    EXPECT_NE(errorOf([] { come::parseTexts("x#a/DET#3.0#1.0\n", "t.txt"); }).find("t.txt:1:"),
              std::string::npos);
    EXPECT_NE(errorOf([] { come::parseTexts("\n\n", "t.txt"); }).find("no caption lines"),
              std::string::npos);
    EXPECT_NE(
        errorOf([] { come::parseSplitIds("000001\n../etc/passwd\n", "s.txt"); }).find("s.txt:2:"),
        std::string::npos);
    EXPECT_NE(errorOf([] {
                  come::parseSplitIds("a\nb\na\n", "s.txt");
              }).find("s.txt:3: id \"a\" listed twice"),
              std::string::npos);
    EXPECT_NE(errorOf([] {
                  come::parseLabels("id\tcontent\tstyle\nx\twalk\n", "l.tsv");
              }).find("l.tsv:2:"),
              std::string::npos);
    EXPECT_NE(
        errorOf([] { come::loadMotionDataset("/nonexistent-come", "train"); }).find("train.txt"),
        std::string::npos);
    write(dir / "new_joint_vecs/000002.npy", "not an npy file");
    EXPECT_NE(errorOf([&] { come::loadMotionDataset(dir, "train"); }).find("000002"),
              std::string::npos);
}

TEST(Dataset, TrainingWindowFollowsHumanML3DsCropRule) {
    std::mt19937_64 rng(7);
    std::set<int> lengths;
    for (int i = 0; i < 2000; ++i) {
        const int frames = 40 + static_cast<int>(come::uniformBelow(rng, 400));
        const come::FrameWindow w = come::trainingWindow(frames, rng);
        ASSERT_GE(w.length, 40);
        ASSERT_LE(w.length, 196);
        ASSERT_LE(w.start + w.length, frames);
        ASSERT_GE(w.start, 0);
        if (frames >= 44) {
            ASSERT_EQ(w.length % 4, 0) << frames;
        }
        lengths.insert(w.length);
    }
    EXPECT_TRUE(lengths.count(196) && lengths.count(192));  // the "double" coin shortens by 4
    std::mt19937_64 a(3), b(3);
    for (int i = 0; i < 50; ++i) {
        const auto wa = come::trainingWindow(300, a), wb = come::trainingWindow(300, b);
        EXPECT_EQ(wa.start, wb.start);
        EXPECT_EQ(wa.length, wb.length);
    }
    const come::FrameWindow e = come::evaluationWindow(300);
    EXPECT_EQ(e.length, 196);
    EXPECT_EQ(e.start, 52);
    EXPECT_EQ(come::evaluationWindow(101).length, 100);
    EXPECT_EQ(come::evaluationWindow(41).length, 40);
}

TEST(DatasetSplit, StratifiedDeterministicAndDisjoint) {
    std::vector<come::SplitTake> takes;
    for (const char* content : {"walk", "run"})
        for (const char* style : {"normal", "old"})
            for (int t = 0; t < 40; ++t)
                takes.push_back({std::string(content) + "_" + style + "_" + std::to_string(t),
                                 std::string(content) + "/" + style, content});
    for (const char* style : {"a", "b", "c", "d", "e", "f", "g", "h", "i", "j"})  // singletons
        takes.push_back({std::string("bow_") + style, std::string("bow/") + style, "bow"});
    const auto split = come::splitTakes(takes);
    ASSERT_EQ(split.size(), takes.size());
    std::map<std::string, std::map<come::Split, int>> counts;
    for (const auto& t : takes)
        counts[t.stratum.substr(0, 3) == "bow" ? "bow" : t.stratum][split.at(t.take)]++;
    for (const char* stratum : {"walk/normal", "walk/old", "run/normal", "run/old"}) {
        EXPECT_EQ(counts[stratum][come::Split::Test], 6) << stratum;  // 15 % of 40
        EXPECT_EQ(counts[stratum][come::Split::Val], 2) << stratum;   // 5 % of 40
    }
    EXPECT_EQ(counts["bow"][come::Split::Test], 2);  // the pooled singletons: 15 % of 10
    EXPECT_EQ(split, come::splitTakes(takes));       // deterministic
    come::SplitOptions other;
    other.seed = 99;
    EXPECT_NE(split, come::splitTakes(takes, other));
    takes.push_back(takes.front());
    EXPECT_THROW(come::splitTakes(takes), std::invalid_argument);
}

}  // namespace

TEST(Dataset, NameForShippedFilesIsTheFolderNotTheMachinePath) {
    EXPECT_EQ(come::datasetName("/home/studio/out/train-default/bandai-namco-motion"),
              "bandai-namco-motion");
    EXPECT_EQ(come::datasetName("out/mocap/"), "mocap");
    EXPECT_EQ(come::datasetName("out/mocap/./"), "mocap");
    const std::string here = come::datasetName(".");
    EXPECT_FALSE(here.empty());
    EXPECT_EQ(here.find('/'), std::string::npos);
}
