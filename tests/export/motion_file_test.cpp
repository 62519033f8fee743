// Exported files read back as joints (readMotionFileJoints, what the viewer previews): BVH and GLB
// written by our exporter onto the SMPL skeleton, the mannequin, a Mixamo-named rig and the Bandai
// rig (centimetres) give back the clip they were made from; files without motion, of other types
// or with rigs that cannot be mapped are refused naming the file.
#include "come/skeleton/motion_file.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "come/skeleton/atomic_file.hpp"
#include "come/skeleton/bvh.hpp"
#include "come/skeleton/export_clip.hpp"
#include "come/skeleton/features.hpp"
#include "come/skeleton/mannequin.hpp"
#include "come/skeleton/npy.hpp"
#include "come/skeleton/retarget.hpp"
#include "come/skeleton/target_skeleton.hpp"
#include "support/shared_dir.hpp"
#include "test_rigs.hpp"

namespace come {
namespace {

namespace fs = std::filesystem;

float legLength(const JointClip& clip) {
    return static_cast<float>(meanLegLength(clip));
}

// Mean joint distance (metres) between two clips, the second brought to the first's size and
// its frame-0 pelvis onto the first's over the ground.
double meanDistance(const JointClip& a, const JointClip& b) {
    const float scale = legLength(a) / legLength(b);
    glm::vec3 shift = a.at(0, kPelvis) - b.at(0, kPelvis) * scale;
    shift.y = 0.0f;
    double sum = 0.0;
    for (int f = 0; f < a.frames; ++f)
        for (int j = 0; j < kNumJoints; ++j)
            sum += glm::distance(a.at(f, j), b.at(f, j) * scale + shift);
    return sum / (a.frames * kNumJoints);
}

// Mean cosine between the clips' limb, spine and neck bones (parent joint to joint); the hips,
// collars and feet hang off their parents at offsets each rig's own proportions fix.
double meanLimbCosine(const JointClip& a, const JointClip& b) {
    double sum = 0.0;
    int n = 0;
    for (int f = 0; f < a.frames; ++f)
        for (int j = 1; j < kNumJoints; ++j) {
            if (j == kLeftHip || j == kRightHip || j == kLeftCollar || j == kRightCollar ||
                j == kNeck || j == kLeftFoot || j == kRightFoot)
                continue;
            const int p = kJointParents[j];
            const glm::vec3 u = a.at(f, j) - a.at(f, p), v = b.at(f, j) - b.at(f, p);
            if (glm::length(u) < 1e-4f || glm::length(v) < 1e-4f) continue;  // an unmapped joint
            sum += glm::dot(glm::normalize(u), glm::normalize(v));
            ++n;
        }
    return sum / n;
}

Character skeletonOnly(const char* name, Skeleton skeleton) {
    Character c;
    c.name = name;
    c.skeleton = std::move(skeleton);
    return c;
}

// The clip retargeted onto `character` and written as `file` (GLB or BVH) at `fps`.
void writeExported(const Character& character, const JointClip& clip, const FeatureClip& features,
                   float fps, const fs::path& file) {
    ExportRequest request;
    request.fps = fps;
    const RetargetResult r =
        retargetForExport(character.skeleton, autoJointMap(character.skeleton, file.string()), clip,
                          &features, request);
    writeExportedAnimation(file.string(), character, r.animation);
}

// The Mixamo-named rig (bones along their local Y, so the BVH's zero pose is no pose) with every
// bone renamed: mapped by its shape, on the file's first frame.
Character anonymousRig() {
    Character c = skeletonOnly("anonymous", test::mixamoNamedSkeleton());
    for (size_t b = 0; b < c.skeleton.bones.size(); ++b)
        c.skeleton.bones[b].name = "Bone." + std::to_string(b);
    return c;
}

TEST(MotionFile, ExportedFilesReadBackAsTheirClip) {
    COME_REQUIRE_SHARED(path, "data/humanml3d-reference/new_joint_vecs/012314.npy");
    const FeatureClip features = readFeatureClip(path);
    const JointClip clip = jointsFromFeatures(features);
    const fs::path dir = test::scratchDir("motion_file");
    struct Case {
        std::string file;
        Character character;
        float fps;
        bool humanml3dProportions;  // joints where HumanML3D's are: positions compared too
    };
    const Case cases[] = {
        {"smpl.bvh", resolveCharacter("builtin:smpl"), 20.0f, true},
        {"mannequin.glb", makeMannequin(), 30.0f, true},
        {"mixamo.bvh", skeletonOnly("mixamo", test::mixamoNamedSkeleton()), 60.0f, true},
        {"bandai.bvh", resolveCharacter("builtin:bandai"), 30.0f, false},
        {"anonymous.bvh", anonymousRig(), 30.0f, true},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.file);
        ExportRequest request;
        request.fps = c.fps;
        const Skeleton& skeleton = c.character.skeleton;
        const RetargetResult r =
            retargetForExport(skeleton, autoJointMap(skeleton, c.file), clip, &features, request);
        const std::string file = (dir / c.file).string();
        writeExportedAnimation(file, c.character, r.animation);
        const MotionFileJoints back = readMotionFileJoints(file);
        if (c.file.find(".bvh") != std::string::npos) {  // glTF keys are sampled at 20 fps
            EXPECT_NEAR(back.sourceFps, c.fps, 1e-3);
            EXPECT_EQ(back.sourceFrames, r.animation.frames);
        }
        // Resampled to 20 fps within the file's duration: the clip's frames, or one fewer.
        EXPECT_LE(back.joints.frames, clip.frames);
        EXPECT_GE(back.joints.frames, clip.frames - 1);
        JointClip head(back.joints.frames);
        std::copy(clip.positions.begin(), clip.positions.begin() + head.positions.size(),
                  head.positions.begin());
        const double error = meanDistance(head, back.joints);
        const double cosine = meanLimbCosine(head, back.joints);
        std::printf(
            "[motion file] %-14s %d frames at %g fps -> %d, %.4f m per unit, mean joint "
            "error %.1f mm, limb cosine %.4f\n",
            c.file.c_str(), back.sourceFrames, back.sourceFps, back.joints.frames,
            back.metresPerUnit, error * 1000, cosine);
        EXPECT_GT(cosine, 0.97);
        if (c.humanml3dProportions) {
            EXPECT_LT(error, 0.03);
        }
        // Legs as long as HumanML3D's target skeleton's, whatever the file's units.
        const float targetLegs = humanml3dTargetLegLength();
        EXPECT_NEAR(legLength(back.joints), targetLegs, 0.03f * targetLegs);
    }
}

// `come export --in take.bvh`: a motion file of one rig retargeted onto another character.
TEST(MotionFile, ExportRetargetsAMotionFileOntoAnotherCharacter) {
    COME_REQUIRE_SHARED(path, "data/humanml3d-reference/new_joint_vecs/012314.npy");
    const FeatureClip features = readFeatureClip(path);
    const JointClip clip = jointsFromFeatures(features);
    const fs::path dir = test::scratchDir("motion_file_export");
    writeExported(resolveCharacter("builtin:bandai"), clip, features, 30.0f, dir / "take.bvh");

    ExportRequest again;
    again.input = (dir / "take.bvh").string();
    again.output = (dir / "mannequin.glb").string();
    again.fps = 20.0f;
    const ExportSummary s = exportClip(again);
    EXPECT_EQ(s.character, "builtin:mannequin");
    const MotionFileJoints back = readMotionFileJoints(again.output);
    // HumanML3D processing on the way in keeps all but the last frame and starts the clip at the
    // origin facing +Z, as the reference clip does.
    EXPECT_NEAR(back.joints.frames, clip.frames - 1, 1);
    JointClip head(back.joints.frames);
    std::copy(clip.positions.begin(), clip.positions.begin() + head.positions.size(),
              head.positions.begin());
    const double cosine = meanLimbCosine(head, back.joints);
    std::printf("[motion file] bandai BVH -> mannequin GLB: limb cosine %.4f\n", cosine);
    EXPECT_GT(cosine, 0.95);
}

// A Z-up file (the SMPL BVH under a root turned +90 degrees about X, as Z-up tools write them)
// stands up again: the same joints as the Y-up file.
TEST(MotionFile, AZUpFileIsTurnedUpright) {
    COME_REQUIRE_SHARED(path, "data/humanml3d-reference/new_joint_vecs/012314.npy");
    const FeatureClip features = readFeatureClip(path);
    const JointClip clip = jointsFromFeatures(features);
    const fs::path dir = test::scratchDir("motion_file_up");
    writeExported(resolveCharacter("builtin:smpl"), clip, features, 20.0f, dir / "y_up.bvh");
    BvhClip zUp = readBvh(dir / "y_up.bvh");
    const int channels = zUp.channelCount();
    std::vector<float> motion;
    for (int f = 0; f < zUp.frames; ++f) {
        motion.push_back(90.0f);
        motion.insert(motion.end(), zUp.frame(f), zUp.frame(f) + channels);
    }
    BvhJoint root;
    root.name = "ZUp";
    root.channels = {BvhChannel::Xrotation};
    for (auto& j : zUp.joints) j.parent = j.parent < 0 ? 0 : j.parent + 1;
    zUp.joints.insert(zUp.joints.begin(), root);
    zUp.motion = std::move(motion);
    writeBvh(dir / "z_up.bvh", zUp);
    const MotionFileJoints a = readMotionFileJoints((dir / "y_up.bvh").string());
    const MotionFileJoints b = readMotionFileJoints((dir / "z_up.bvh").string());
    EXPECT_EQ(a.upAxis, "+Y");
    EXPECT_EQ(b.upAxis, "+Z");
    ASSERT_EQ(a.joints.frames, b.joints.frames);
    float worst = 0.0f;
    for (size_t i = 0; i < a.joints.positions.size(); ++i)
        worst = std::max(worst, glm::distance(a.joints.positions[i], b.joints.positions[i]));
    EXPECT_LT(worst, 1e-3f);

    // The axis named instead of detected: "+Z" for the Z-up file gives the same joints; "+Y"
    // (wrong for it) leaves it lying, its head along +Z from the pelvis rather than above; an
    // unknown name is refused naming the file.
    const MotionFileJoints named = readMotionFileJoints((dir / "z_up.bvh").string(), {}, "+Z");
    EXPECT_EQ(named.upAxis, "+Z");
    EXPECT_EQ(named.joints.positions, b.joints.positions);
    const MotionFileJoints lying = readMotionFileJoints((dir / "z_up.bvh").string(), {}, "+Y");
    EXPECT_EQ(lying.upAxis, "+Y");
    const glm::vec3 up = lying.joints.at(0, kHead) - lying.joints.at(0, kPelvis);
    EXPECT_GT(up.z, 0.8f * glm::length(up));
    try {
        readMotionFileJoints((dir / "z_up.bvh").string(), {}, "up");
        ADD_FAILURE() << "an unknown axis was accepted";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("z_up.bvh"), std::string::npos) << e.what();
    }
}

TEST(MotionFile, FilesWithoutUsableMotionAreRefusedNamingThem) {
    const fs::path dir = test::scratchDir("motion_file_errors");
    const auto expectError = [](const std::string& file, const std::string& part) {
        try {
            readMotionFileJoints(file);
            ADD_FAILURE() << file << " was read";
        } catch (const std::runtime_error& e) {
            EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << e.what();
        }
    };
    expectError((test::sourceDir() / "assets/characters/mannequin.glb").string(), "animation");
    const std::string text = (dir / "notes.txt").string();
    writeFileAtomically(text, "not motion\n");
    expectError(text, "not a motion file");
    EXPECT_FALSE(isMotionFilePath(text));
    EXPECT_TRUE(isMotionFilePath("a/B.BVH") && isMotionFilePath("c.glb") &&
                isMotionFilePath("d.Fbx"));
    // A three-bone chain is no humanoid.
    const std::string chain = (dir / "chain.bvh").string();
    writeFileAtomically(chain,
                        "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition "
                        "Zposition\n JOINT b\n {\n  OFFSET 0 1 0\n  CHANNELS 3 Zrotation "
                        "Xrotation Yrotation\n  End Site\n  {\n   OFFSET 0 1 0\n  }\n }\n}\n"
                        "MOTION\nFrames: 2\nFrame Time: 0.05\n0 0 0 0 0 0\n0 0 0 0 0 0\n");
    expectError(chain, "chain.bvh");
}

}  // namespace
}  // namespace come
