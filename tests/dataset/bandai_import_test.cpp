// The importer on a handful of real Bandai Namco clips, extracted once from ../shared's archives:
// what the motions do must survive FK, the rig map, resampling and HumanML3D's processing.
#include "come/skeleton/bandai_import.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>

#include <unistd.h>

#include "come/skeleton/atomic_file.hpp"
#include "come/skeleton/contact_sheet.hpp"
#include "come/skeleton/dataset.hpp"
#include "come/skeleton/dataset_split.hpp"
#include "come/skeleton/npy.hpp"
#include "support/expect_error.hpp"
#include "support/shared_dir.hpp"

namespace fs = std::filesystem;

namespace {

const char* kDataset2Files[] = {"dataset-2_walk_normal_001",
                                "dataset-2_walk_normal_002",
                                "dataset-2_walk-turn-left_normal_001",
                                "dataset-2_walk-turn-left_normal_002",
                                "dataset-2_raise-up-right-hand_normal_001",  // short
                                "dataset-2_raise-up-right-hand_normal_005",
                                "dataset-2_raise-up-right-hand_normal_024",
                                "dataset-2_raise-up-right-hand_normal_025"};

// Extracts the subset once per build tree (the 77 MB dataset-2 stream is decompressed once);
// returns the folder holding Bandai-Namco-Research-Motiondataset-{1,2}, or empty when
// ../shared is missing.
fs::path extractedSubset() {
    static fs::path cached;
    if (!cached.empty()) return cached;
    const auto shared = come::test::sharedDir();
    if (!shared) return {};
    const fs::path archives = *shared / "data/bandai-namco";
    // Extracted into a private folder and renamed into place, so that test processes run in
    // parallel by ctest -j never see a half-extracted subset.
    const fs::path dir = come::test::binaryDir() / "test-data/bandai-subset-v1";
    if (!fs::exists(dir / "dataset")) {
        const fs::path tmp =
            come::test::binaryDir() / ("test-data/.bandai-subset-" + std::to_string(::getpid()));
        fs::remove_all(tmp);
        fs::create_directories(tmp);
        std::string patterns2 = "'*/cfg/*'";
        for (const char* f : kDataset2Files) patterns2 += std::string(" '*/data/") + f + ".*'";
        const std::string cmd2 = "tar -xJf '" +
                                 (archives / "bandai-namco-motion-dataset-2.tar.xz").string() +
                                 "' -C '" + tmp.string() + "' --wildcards " + patterns2;
        const std::string cmd1 =
            "tar -xJf '" + (archives / "bandai-namco-motion-dataset-1.tar.xz").string() + "' -C '" +
            tmp.string() + "' --wildcards '*/cfg/*' '*/data/dataset-1_bye_old_001.*'";
        if (std::system(cmd2.c_str()) != 0 || std::system(cmd1.c_str()) != 0)
            throw std::runtime_error("extracting the Bandai Namco subset failed: " + cmd2);
        std::error_code ec;
        fs::create_directories(dir, ec);
        fs::rename(tmp / "dataset", dir / "dataset", ec);  // fails harmlessly if another won
        fs::remove_all(tmp, ec);
    }
    cached = dir / "dataset";
    return cached;
}

struct Imported {
    fs::path input, out;
    come::BandaiImportReport report;
};

// One import shared by the tests of this file, with a corrupt BVH added to the input.
const Imported& imported() {
    static std::unique_ptr<Imported> result;
    if (result) return *result;
    const fs::path subset = extractedSubset();
    auto r = std::make_unique<Imported>();
    const fs::path root = come::test::scratchDir("import");
    r->input = root / "input";
    fs::create_directories(r->input);
    fs::copy(subset, r->input, fs::copy_options::recursive);
    // A truncated copy of a real file, with valid labels: must be reported and skipped.
    const fs::path data2 = r->input / "Bandai-Namco-Research-Motiondataset-2/data";
    const std::string walk =
        come::readFileLimited(data2 / "dataset-2_walk_normal_002.bvh", 1 << 24);
    come::writeFileAtomically(data2 / "dataset-2_walk_normal_099.bvh",
                              walk.substr(0, walk.size() / 2));
    fs::copy_file(data2 / "dataset-2_walk_normal_002.json",
                  data2 / "dataset-2_walk_normal_099.json");
    come::BandaiImportOptions options;
    options.input = r->input;
    options.output = root / "out";
    options.rigMap = come::test::sourceDir() / "assets/rigs/bandai.json";
    options.captions = come::test::sourceDir() / "assets/captions/bandai.json";
    options.jobs = 2;
    options.valFraction = 0.0;
    options.testFraction = 0.4;  // a test take in each content pool of this small subset
    options.progress = false;
    r->out = options.output;
    r->report = come::importBandai(options);
    result = std::move(r);
    return *result;
}

#define REQUIRE_SUBSET()                                                                    \
    COME_REQUIRE_SHARED(archive, "data/bandai-namco/bandai-namco-motion-dataset-2.tar.xz"); \
    const Imported& data = imported()

std::vector<std::string> lines(const fs::path& path) {
    std::vector<std::string> out;
    std::ifstream in(path);
    for (std::string l; std::getline(in, l);)
        if (!l.empty()) out.push_back(l);
    return out;
}

// The take of an id: without the M prefix and a _wNN window suffix.
std::string takeOf(std::string id) {
    if (!id.empty() && id[0] == 'M') id.erase(0, 1);
    const size_t w = id.rfind("_w");
    if (w != std::string::npos && w + 4 == id.size()) id.erase(w);
    return id;
}

TEST(BandaiImport, ReportsShortAndCorruptFilesAndWritesNothingForThem) {
    REQUIRE_SUBSET();
    EXPECT_EQ(data.report.sources, 10);
    EXPECT_EQ(data.report.skippedShort, 1);  // raise-up-right-hand_normal_001: 39 frames
    EXPECT_EQ(data.report.failed, 1);        // the truncated walk_normal_099
    EXPECT_EQ(data.report.clips, 8);
    bool corruptNamed = false;
    for (const auto& p : data.report.problems)
        if (p.find("dataset-2_walk_normal_099.bvh") != std::string::npos) corruptNamed = true;
    EXPECT_TRUE(corruptNamed);
    for (const char* dir : {"new_joints", "new_joint_vecs", "texts"})
        for (const auto& e : fs::directory_iterator(data.out / dir)) {
            EXPECT_EQ(e.path().filename().string().find("_099"), std::string::npos) << e.path();
            EXPECT_EQ(e.path().filename().string().find("hand_normal_001"), std::string::npos);
            EXPECT_NE(e.path().filename().string()[0], '.') << "temporary left: " << e.path();
        }
}

TEST(BandaiImport, WalkTravelsForwardAlongPlusZ) {
    REQUIRE_SUBSET();
    const come::JointClip j = come::readJointClip(data.out / "new_joints/b2_walk_normal_001.npy");
    ASSERT_GT(j.frames, 100);
    const glm::vec3 travel = j.at(j.frames - 1, come::kPelvis) - j.at(0, come::kPelvis);
    EXPECT_GT(travel.z, 5.0f);  // about 10 m in 9 s
    EXPECT_LT(std::fabs(travel.x), 0.15f * travel.z);
    // Facing +Z puts the left hip on +X (HumanML3D's convention).
    EXPECT_GT(j.at(0, come::kLeftHip).x - j.at(0, come::kRightHip).x, 0.1f);
    EXPECT_NEAR(j.at(0, come::kPelvis).y, 0.93f, 0.1f);  // metres, feet on the floor
}

TEST(BandaiImport, WalkTurnLeftTurnsTowardPlusX) {
    REQUIRE_SUBSET();
    int mirrors = 0;
    for (const char* id : {"b2_walk-turn-left_normal_001", "b2_walk-turn-left_normal_002"}) {
        const come::JointClip j =
            come::readJointClip(data.out / "new_joints" / (std::string(id) + ".npy"));
        const glm::vec3 f0 = come::facingDirection(j, 0);
        const glm::vec3 f1 = come::facingDirection(j, j.frames - 1);
        EXPECT_GT(f0.z, 0.9f) << id;  // HumanML3D faces the first frame along +Z
        // Heading change, positive from +Z toward +X (the body's left).
        const float turn = std::atan2(f0.z * f1.x - f0.x * f1.z, f0.x * f1.x + f0.z * f1.z);
        EXPECT_GT(turn, 0.9f) << id;  // more than ~50 degrees to the left
        const glm::vec3 travel = j.at(j.frames - 1, come::kPelvis) - j.at(0, come::kPelvis);
        EXPECT_GT(travel.x, 0.3f) << id;
        // Its mirror (only training clips have one) turns right.
        const fs::path mirror = data.out / "new_joints" / ("M" + std::string(id) + ".npy");
        if (fs::exists(mirror)) {
            ++mirrors;
            const come::JointClip m = come::readJointClip(mirror);
            const glm::vec3 g1 = come::facingDirection(m, m.frames - 1);
            EXPECT_LT(g1.x, -0.5f) << id;
        }
    }
    // The two takes form one pool (too few for a stratum): 40% test puts one in test and the
    // other in training, which is mirrored.
    EXPECT_EQ(mirrors, 1);
}

TEST(BandaiImport, RaiseRightHandLiftsTheRightWristAboveTheHead) {
    REQUIRE_SUBSET();
    const come::JointClip j =
        come::readJointClip(data.out / "new_joints/b2_raise-up-right-hand_normal_005.npy");
    float right = -1.0f, left = -1.0f;
    for (int f = 0; f < j.frames; ++f) {
        right = std::max(right, j.at(f, come::kRightWrist).y - j.at(f, come::kHead).y);
        left = std::max(left, j.at(f, come::kLeftWrist).y - j.at(f, come::kHead).y);
    }
    EXPECT_GT(right, 0.05f);
    EXPECT_LT(left, -0.2f);
    const auto text = come::parseTexts(
        come::readFileLimited(data.out / "texts/b2_raise-up-right-hand_normal_005.txt", 1 << 16),
        "t");
    EXPECT_GE(text.size(), 4u);
    for (const auto& t : text) EXPECT_NE(t.caption.find("right"), std::string::npos);
}

TEST(BandaiImport, SplitsAreDisjointByTakeAndOnlyTrainingClipsAreMirrored) {
    REQUIRE_SUBSET();
    const auto train = lines(data.out / "train.txt");
    const auto val = lines(data.out / "val.txt");
    const auto test = lines(data.out / "test.txt");
    ASSERT_FALSE(train.empty());
    ASSERT_FALSE(test.empty());
    std::map<std::string, std::string> splitOfTake;
    for (const auto& [name, ids] : {std::pair{"train", &train}, {"val", &val}, {"test", &test}})
        for (const auto& id : *ids) {
            auto [it, inserted] = splitOfTake.emplace(takeOf(id), name);
            EXPECT_TRUE(inserted || it->second == name)
                << id << " in " << name << " and " << it->second;
        }
    std::set<std::string> trainSet(train.begin(), train.end());
    for (const auto& id : train) {
        if (id[0] == 'M') continue;
        EXPECT_TRUE(trainSet.count("M" + id)) << id;
        for (const char* dir : {"new_joints/", "new_joint_vecs/"})
            EXPECT_TRUE(fs::exists(data.out / (dir + ("M" + id) + ".npy"))) << id;
    }
    for (const auto* ids : {&val, &test})
        for (const auto& id : *ids) {
            EXPECT_NE(id[0], 'M');
            EXPECT_FALSE(fs::exists(data.out / ("new_joint_vecs/M" + id + ".npy"))) << id;
        }
    // The dataset-1 clip is there too, and the mirrored caption swaps sides. It is alone in
    // its pool, and a pool of one take always trains (a test split needs a take left over).
    EXPECT_TRUE(fs::exists(data.out / "texts/b1_bye_old_001.txt"));
    ASSERT_TRUE(trainSet.count("Mb1_bye_old_001"));
    const auto original = come::readFileLimited(data.out / "texts/b1_bye_old_001.txt", 1 << 16);
    const auto mirrored = come::readFileLimited(data.out / "texts/Mb1_bye_old_001.txt", 1 << 16);
    EXPECT_NE(original.find("right"), std::string::npos) << original;
    EXPECT_NE(mirrored.find("left"), std::string::npos) << mirrored;
    EXPECT_EQ(mirrored.find("right"), std::string::npos) << mirrored;
}

TEST(BandaiImport, EveryFileParsesAndShapesMatch) {
    REQUIRE_SUBSET();
    const auto stats = come::loadNormalizationStats(data.out / "Mean.npy", data.out / "Std.npy");
    ASSERT_EQ(stats.mean.size(), 263u);
    ASSERT_EQ(stats.std.size(), 263u);
    for (float s : stats.std) EXPECT_GT(s, 0.0f);
    for (const auto& id : lines(data.out / "all.txt")) {
        const auto texts = come::parseTexts(
            come::readFileLimited(data.out / "texts" / (id + ".txt"), 1 << 16), id);
        EXPECT_GE(texts.size(), 4u);
        for (const auto& t : texts) {
            EXPECT_EQ(t.start, 0.0f);
            EXPECT_EQ(t.end, 0.0f);
            EXPECT_FALSE(t.tokens.empty());
        }
        const come::FeatureClip f =
            come::readFeatureClip(data.out / "new_joint_vecs" / (id + ".npy"));
        const come::JointClip j = come::readJointClip(data.out / "new_joints" / (id + ".npy"));
        EXPECT_EQ(f.frames, j.frames) << id;
        EXPECT_GE(f.frames, 39) << id;  // >= 40 joint frames -> >= 39 feature rows
    }
}

TEST(BandaiImport, TheReaderLoadsTheImportedFolder) {
    REQUIRE_SUBSET();
    const come::MotionDataset train = come::loadMotionDataset(data.out, "train", {39});
    EXPECT_EQ(train.items.size(), lines(data.out / "train.txt").size());
    ASSERT_TRUE(train.stats.has_value());
    for (const auto& item : train.items) {
        EXPECT_FALSE(item.content.empty()) << item.name;
        EXPECT_EQ(item.mirrored, item.id[0] == 'M');
        EXPECT_EQ(item.features.frames, item.frames());
    }
}

TEST(BandaiImport, RefusesToOverwriteAFolderThatIsNotAnImport) {
    REQUIRE_SUBSET();
    const fs::path out = come::test::scratchDir("not-an-import");
    std::ofstream(out / "precious.txt") << "keep me\n";
    come::BandaiImportOptions options;
    options.input = data.input;
    options.output = out;
    options.rigMap = come::test::sourceDir() / "assets/rigs/bandai.json";
    options.captions = come::test::sourceDir() / "assets/captions/bandai.json";
    options.overwrite = true;
    options.progress = false;
    come::test::expectThrowNaming([&] { come::importBandai(options); }, out.string());
    EXPECT_TRUE(fs::exists(out / "precious.txt"));
}

// The folder the archives were unpacked into holds dataset/Bandai-Namco-Research-Motiondataset-N/:
// the sources are found from there, from dataset/ and from one part alone.
TEST(BandaiImport, FindsThePartsWhereTheArchivesWereUnpacked) {
    REQUIRE_SUBSET();
    (void)data;  // the import itself is not needed here, only the extracted subset
    const fs::path parts = extractedSubset();
    std::vector<std::string> problems;
    const auto fromParts = come::findBandaiSources(parts, problems);
    const auto fromUnpacked = come::findBandaiSources(parts.parent_path(), problems);
    ASSERT_EQ(fromUnpacked.size(), fromParts.size());
    for (size_t i = 0; i < fromParts.size(); ++i) EXPECT_EQ(fromUnpacked[i].id, fromParts[i].id);
    EXPECT_EQ(fromParts.size(), std::size(kDataset2Files) + 1);
    const auto one =
        come::findBandaiSources(parts / "Bandai-Namco-Research-Motiondataset-1", problems);
    ASSERT_EQ(one.size(), 1u);
    EXPECT_NE(one[0].id.find("bye_old_001"), std::string::npos) << one[0].id;
    const fs::path empty = come::test::scratchDir("no-bandai");
    fs::create_directories(empty / "a/b/c");
    try {
        come::findBandaiSources(empty, problems);
        ADD_FAILURE() << "a folder without the dataset was accepted";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find(empty.string()), std::string::npos) << e.what();
    }
}

}  // namespace
