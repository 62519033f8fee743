// `come import` on data that is not in Bandai's layout: Bandai takes retargeted by our exporter
// onto other rigs (Mixamo names as BVH, the mannequin as GLB, a rig whose bones no naming rule
// knows as BVH) in a plain folder with a captions CSV, imported again. The joints match the
// direct import of the same takes; bad takes and bad caption rows are reported one line each and
// the rest is imported.
#include "come/skeleton/takes_import.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "../bvh/bandai_files.hpp"
#include "../export/test_rigs.hpp"
#include "come/skeleton/atomic_file.hpp"
#include "come/skeleton/bandai_import.hpp"
#include "come/skeleton/bvh.hpp"
#include "come/skeleton/dataset.hpp"
#include "come/skeleton/export_clip.hpp"
#include "come/skeleton/features.hpp"
#include "come/skeleton/mannequin.hpp"
#include "come/skeleton/npy.hpp"
#include "come/skeleton/rig_map.hpp"
#include "support/shared_dir.hpp"

namespace come {
namespace {

namespace fs = std::filesystem;

// The importer's own path for a Bandai take: rig map, FK, 30 -> 20 fps.
JointClip directJoints(const fs::path& bvhPath) {
    const BvhClip bvh = readBvh(bvhPath);
    std::vector<std::string> names;
    for (const BvhJoint& j : bvh.joints) names.push_back(j.name);
    const RigMap rig = readRigMap(test::sourceDir() / "assets/rigs/bandai.json");
    return resampleJoints(jointsFromBvh(bvh, bindRigMap(rig, names, bvhPath.string())),
                          1.0 / bvh.frameTime, kFps);
}

// Mean distance of the joints relative to the pelvis (the pose), frame by frame.
double meanPoseDistance(const JointClip& a, const JointClip& b) {
    const int frames = std::min(a.frames, b.frames);
    double sum = 0.0;
    for (int f = 0; f < frames; ++f)
        for (int j = 0; j < kNumJoints; ++j)
            sum += glm::distance(a.at(f, j) - a.at(f, kPelvis), b.at(f, j) - b.at(f, kPelvis));
    return sum / (frames * kNumJoints);
}

// Length of the pelvis path over the ground.
double groundPath(const JointClip& clip, int frames) {
    double sum = 0.0;
    for (int f = 1; f < frames; ++f) {
        glm::vec3 d = clip.at(f, kPelvis) - clip.at(f - 1, kPelvis);
        d.y = 0.0f;
        sum += glm::length(d);
    }
    return sum;
}

void exportOnto(const Character& character, const JointClip& joints, const fs::path& file) {
    ExportRequest request;
    request.fps = 30.0f;
    const FeatureClip features = featuresFromJoints(joints);
    const JointClip canonical = jointsFromFeatures(features);
    const RetargetResult r =
        retargetForExport(character.skeleton, autoJointMap(character.skeleton, file.string()),
                          canonical, &features, request);
    fs::create_directories(file.parent_path());
    writeExportedAnimation(file.string(), character, r.animation);
}

TEST(TakesImport, ExportedTakesOfOtherRigsImportAsTheDirectImport) {
    COME_REQUIRE_BANDAI_CLIPS(clips);
    const fs::path dir = test::scratchDir("takes_import");
    const fs::path takes = dir / "takes";
    const auto& names = test::bandaiClipNames();  // walk, bow, kick
    std::vector<JointClip> direct;
    for (const auto& n : names) direct.push_back(directJoints(clips / (n + ".bvh")));

    Character mixamo;
    mixamo.name = "mixamo";
    mixamo.skeleton = test::mixamoNamedSkeleton();
    Character anonymous = mixamo;
    for (size_t b = 0; b < anonymous.skeleton.bones.size(); ++b)
        anonymous.skeleton.bones[b].name = "Bone." + std::to_string(b);
    exportOnto(mixamo, direct[0], takes / "mixamo" / "walk.bvh");
    exportOnto(makeMannequin(), direct[1], takes / "glb" / "bow.glb");
    exportOnto(anonymous, direct[2], takes / "anon" / "kick_take.bvh");
    fs::copy_file(takes / "mixamo" / "walk.bvh", takes / "extra.bvh");  // no caption names it
    writeFileAtomically(takes / "broken.bvh", "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0\n");
    const fs::path csv = dir / "captions.csv";
    writeFileAtomically(csv,
                        "file,caption,start,end,content,style,split\n"
                        "mixamo/walk.bvh,A person walks forward.,,,walk,normal,\n"            // 2
                        "mixamo/walk.bvh,\"Someone walks, calmly.\",0.5,3.0,walk,normal,\n"   // 3
                        "bow.glb,A person bows.,,,bow,active,\n"                              // 4
                        "anon/*.bvh,A person kicks with the right leg.,,,kick,normal,test\n"  // 5
                        "broken.bvh,A person falls over.,,,fall,normal,\n"                    // 6
                        "missing.bvh,A person is missing.,,,walk,normal,\n"                   // 7
                        "bow.glb,,,,bow,active,\n"                                            // 8
                        "bow.glb,A person bows slowly.,2.0,1.0,bow,active,\n"                 // 9
                        "anon/*.bvh,A person kicks high.,,,kick,normal,train\n"               // 10
                        "bow.glb,A person bows low.,,,bow,active,later\n"                     // 11
                        "bow.glb,A person bows.,,,bow,active,\n");                            // 12

    TakesImportOptions options;
    options.input = takes;
    options.captions = csv;
    options.output = dir / "dataset";
    options.progress = false;
    // Three takes: all for training (so mirrored too) but the kick, which its rows pin to test.
    options.testFraction = 0.0;
    options.valFraction = 0.0;
    const ImportReport report = importTakeFolder(options);
    std::string problems;
    for (const auto& p : report.problems) problems += p + "\n";
    std::printf("[takes import] %d clips, %d mirrored; problems:\n%s", report.clips,
                report.mirrored, problems.c_str());
    EXPECT_EQ(report.clips, 3) << problems;
    EXPECT_EQ(report.mirrored, 2) << problems;
    EXPECT_EQ(report.test, 1) << problems;
    EXPECT_EQ(readFileLimited(options.output / "test.txt", 1 << 20), "t_anon_kick_take\n");
    for (const std::string& expected :
         {std::string("broken.bvh"), std::string("extra.bvh: no caption"), csv.string() + ":7",
          csv.string() + ":8: empty caption", csv.string() + ":9",
          csv.string() + ":10: split train, but an earlier row put",
          csv.string() + ":11: split must be train, val or test",
          csv.string() + ":12: the same caption"})
        EXPECT_NE(problems.find(expected), std::string::npos) << expected << "\n" << problems;

    // The imported joints against the direct import, both processed as HumanML3D does.
    const char* ids[] = {"t_mixamo_walk", "t_glb_bow", "t_anon_kick_take"};
    for (size_t i = 0; i < 3; ++i) {
        SCOPED_TRACE(ids[i]);
        const fs::path file = options.output / "new_joints" / (std::string(ids[i]) + ".npy");
        ASSERT_TRUE(fs::exists(file)) << problems;
        const JointClip imported = readJointClip(file);
        const JointClip reference = jointsFromFeatures(featuresFromJoints(direct[i]));
        // Processed twice (one frame fewer each time) and resampled 20 -> 30 -> 20 fps.
        EXPECT_NEAR(imported.frames, reference.frames, 3);
        // Tolerances: the rigs' own proportions (hips, collars, spine) move the joints off the
        // Bandai rig's by about 2 cm; the legs' normalisation changes the path length by ~1%.
        const double pose = meanPoseDistance(imported, reference);
        const int frames = std::min(imported.frames, reference.frames);
        const double path = groundPath(imported, frames), refPath = groundPath(reference, frames);
        std::printf(
            "[takes import] %-18s %d frames, pose distance to the direct import %.1f mm, "
            "pelvis path %.3f m against %.3f m\n",
            ids[i], imported.frames, pose * 1000, path, refPath);
        EXPECT_LT(pose, 0.03);
        EXPECT_NEAR(path, refPath, 0.03 * refPath + 0.02);
        // Mirrored copies are training data only.
        EXPECT_EQ(
            fs::exists(options.output / "new_joint_vecs" / ("M" + std::string(ids[i]) + ".npy")),
            i != 2);
    }
    // The timed caption kept its times; the take stayed whole.
    const std::string walkText =
        readFileLimited(options.output / "texts" / "t_mixamo_walk.txt", 1 << 20);
    EXPECT_NE(walkText.find("Someone walks, calmly.#"), std::string::npos) << walkText;
    EXPECT_NE(walkText.find("#0.5#3.0"), std::string::npos) << walkText;
    EXPECT_NE(readFileLimited(options.output / "train.txt", 1 << 20).find("Mt_glb_bow"),
              std::string::npos);
    // The dataset reader sees the timed caption as its own 2.5-s clip, with its labels.
    const MotionDataset train = loadMotionDataset(options.output, "train");
    bool timedClip = false;
    for (const DatasetItem& item : train.items) {
        if (item.id != "t_mixamo_walk") continue;
        EXPECT_EQ(item.content, "walk");
        if (item.texts.size() == 1 && item.texts[0].caption == "Someone walks, calmly.") {
            timedClip = true;
            EXPECT_EQ(item.startFrame, 10);
            EXPECT_EQ(item.frames(), 50);
        }
    }
    EXPECT_TRUE(timedClip);
}

TEST(TakesImport, UnreadableTablesAreRefusedNamingTheLine) {
    const fs::path dir = test::scratchDir("takes_import_tables");
    std::vector<std::string> problems;
    const auto refused = [&](const std::string& name, const std::string& text,
                             const std::string& part) {
        const fs::path file = dir / name;
        writeFileAtomically(file, text);
        try {
            readTakeCaptions(file, problems);
            ADD_FAILURE() << name << " was read";
        } catch (const std::runtime_error& e) {
            EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
        }
    };
    refused("no_header.csv", "", "header");
    refused("no_caption.csv", "file,start\nwalk.bvh,1\n", "file and caption");
    refused("unknown.csv", "file,caption,speed\n", "unknown column 'speed'");
    refused("open_quote.csv", "file,caption\nwalk.bvh,\"A person\n", "not closed");
    refused("bad.json", "{\"takes\": [{\"file\": \"a.bvh\", \"captions\": [], \"mood\": 1}]}",
            "mood");
    refused("table.txt", "file,caption\n", ".csv or .json");
    // JSON: strings and timed objects; a bad time is one problem line, the rest is read.
    const fs::path json = dir / "captions.json";
    writeFileAtomically(json,
                        "{\"takes\": [{\"file\": \"walks/*.bvh\", \"content\": \"walk\", "
                        "\"captions\": [\"A person walks.\", {\"text\": \"Then turns.\", "
                        "\"start\": 2, \"end\": 4}, {\"text\": \"Bad.\", \"start\": -1}]}]}");
    problems.clear();
    const auto rows = readTakeCaptions(json, problems);
    ASSERT_EQ(rows.size(), 2u);
    EXPECT_EQ(rows[1].start, 2.0);
    EXPECT_EQ(rows[1].end, 4.0);
    EXPECT_EQ(rows[0].content, "walk");
    ASSERT_EQ(problems.size(), 1u);
    EXPECT_NE(problems[0].find("captions[2]"), std::string::npos) << problems[0];
    // A caption that would break the dataset's "caption#tags#start#end" lines is left out.
    problems.clear();
    const fs::path hash = dir / "hash.csv";
    writeFileAtomically(hash,
                        "file,caption\na.bvh,\"Walks #1\"\nb.bvh,\"Two\nlines\"\nc.bvh,Fine.\n");
    ASSERT_EQ(readTakeCaptions(hash, problems).size(), 1u);
    ASSERT_EQ(problems.size(), 2u);
    EXPECT_NE(problems[0].find("hash.csv:2"), std::string::npos) << problems[0];
    EXPECT_NE(problems[1].find("hash.csv:3"), std::string::npos) << problems[1];
}

}  // namespace
}  // namespace come
