// exportMotion is retargetForExport then writeExportedAnimation: the two halves write the same
// file, the format comes from the extension alone, and a refused export writes nothing.
#include "come/skeleton/export_clip.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>
#include <string>

#include "come/skeleton/atomic_file.hpp"
#include "come/skeleton/bvh.hpp"
#include "come/skeleton/glb_export.hpp"
#include "come/skeleton/joint_map.hpp"
#include "come/skeleton/mannequin.hpp"
#include "support/shared_dir.hpp"

namespace come {
namespace {

namespace fs = std::filesystem;

// 30 frames of the SMPL rest pose walking 3 cm a frame along +Z.
JointClip walkingRestPose() {
    const Skeleton s = smplSkeleton();
    Animation a = restAnimation(s, 30, kFps);
    for (int f = 0; f < a.frames; ++f) a.translation(f, 0) += glm::vec3(0, 0, 0.03f * f);
    return characterJointPositions(s, autoJointMap(s, "builtin:smpl"), a, 1.0f);
}

TEST(ExportPipeline, FormatByExtension) {
    EXPECT_EQ(exportFormatOf("a/b.glb"), ExportFormat::kGlb);
    EXPECT_EQ(exportFormatOf("B.GLB"), ExportFormat::kGlb);
    EXPECT_EQ(exportFormatOf("c.Bvh"), ExportFormat::kBvh);
    EXPECT_FALSE(exportFormatOf("c.fbx"));
    EXPECT_FALSE(exportFormatOf("glb"));
}

TEST(ExportPipeline, ExportMotionIsRetargetThenWrite) {
    const fs::path dir = test::scratchDir("export_pipeline");
    const JointClip clip = walkingRestPose();
    for (const std::string name : {"clip.glb", "clip.bvh"}) {
        ExportRequest request;
        request.output = (dir / name).string();
        request.fps = 30.0f;
        request.inPlace = true;
        const ExportSummary s = exportMotion(clip, nullptr, request);
        const Character character = resolveCharacter(s.character);
        const RetargetResult r =
            retargetForExport(character.skeleton, autoJointMap(character.skeleton, s.character),
                              clip, nullptr, request);
        EXPECT_EQ(r.animation.fps, 30.0f);
        EXPECT_EQ(r.animation.frames, s.frames);
        EXPECT_GT(r.animation.frames, clip.frames);
        EXPECT_EQ(r.scale, s.scale);
        const fs::path again = dir / ("again_" + name);
        writeExportedAnimation(again.string(), character, r.animation);
        EXPECT_EQ(readFileLimited(again, 64 << 20), readFileLimited(request.output, 64 << 20))
            << name;
    }
}

// ExportRequest::heading turns the clip about +Y before retargeting: the walk along +Z comes
// out as the same walk along +X, bone for bone (a feature file holds a clip facing +Z).
TEST(ExportPipeline, HeadingTurnsTheClipBeforeRetargeting) {
    const JointClip clip = walkingRestPose();
    const Character character = resolveCharacter("builtin:smpl");
    const JointMap map = autoJointMap(character.skeleton, "builtin:smpl");
    ExportRequest request;
    const RetargetResult facing =
        retargetForExport(character.skeleton, map, clip, nullptr, request);
    request.heading = 1.57079633f;
    const RetargetResult turned =
        retargetForExport(character.skeleton, map, clip, nullptr, request);
    const JointClip facingJoints =
        characterJointPositions(character.skeleton, map, facing.animation, facing.scale);
    const JointClip turnedJoints =
        characterJointPositions(character.skeleton, map, turned.animation, turned.scale);
    ASSERT_EQ(turnedJoints.positions.size(), facingJoints.positions.size());
    for (size_t i = 0; i < facingJoints.positions.size(); ++i) {
        const glm::vec3 a = facingJoints.positions[i], b = turnedJoints.positions[i];
        ASSERT_NEAR(b.x, a.z, 1e-4f) << i;
        ASSERT_NEAR(b.y, a.y, 1e-4f) << i;
        ASSERT_NEAR(b.z, -a.x, 1e-4f) << i;
    }
    EXPECT_NEAR(turnedJoints.at(29, kPelvis).x - turnedJoints.at(0, kPelvis).x, 0.87f, 1e-3f);
}

// A third-party figure whose bone names no naming rule knows ("torso_joint_1", "arm_joint_L_2",
// "leg_joint_R_3"): `come export` maps it from the skeleton's shape, retargets it exactly as it
// retargets the same figure under the mannequin's own names, and saves the map it used, which
// reads back as the same map.
TEST(ExportPipeline, UnknownRigExportsWithAProposedMapThatSavesAndReadsBack) {
    const fs::path dir = test::scratchDir("export_unknown_rig");
    const Character mannequin = makeMannequin();
    const JointMap byName = autoJointMap(mannequin.skeleton, "mannequin");
    Character figure = mannequin;
    for (Bone& b : figure.skeleton.bones) b.name = "extra_joint";
    const auto nameChain = [&](std::initializer_list<int> joints, const std::string& stem) {
        int n = 1;
        for (int j : joints)
            figure.skeleton.bones[byName.bone[j]].name = stem + std::to_string(n++);
    };
    nameChain({kPelvis, kSpine1, kSpine2, kSpine3, kNeck, kHead}, "torso_joint_");
    nameChain({kLeftHip, kLeftKnee, kLeftAnkle, kLeftFoot}, "leg_joint_L_");
    nameChain({kRightHip, kRightKnee, kRightAnkle, kRightFoot}, "leg_joint_R_");
    nameChain({kLeftCollar, kLeftShoulder, kLeftElbow, kLeftWrist}, "arm_joint_L_");
    nameChain({kRightCollar, kRightShoulder, kRightElbow, kRightWrist}, "arm_joint_R_");
    for (size_t b = 0; b < figure.skeleton.bones.size(); ++b)
        if (figure.skeleton.bones[b].name == "extra_joint")
            figure.skeleton.bones[b].name += "_" + std::to_string(b);
    const fs::path figureFile = dir / "figure.glb", namedFile = dir / "named.glb";
    writeGlb(figureFile.string(), figure, nullptr);
    writeGlb(namedFile.string(), mannequin, nullptr);

    const JointClip clip = walkingRestPose();
    ExportRequest request;
    request.character = figureFile.string();
    request.output = (dir / "figure_clip.bvh").string();
    request.saveJointMap = (dir / "figure_map.json").string();
    const ExportSummary s = exportMotion(clip, nullptr, request);
    EXPECT_TRUE(s.automaticJointMap);
    EXPECT_NE(s.jointMapJson.find("\"l_elbow\": \"arm_joint_L_3\""), std::string::npos)
        << s.jointMapJson;
    EXPECT_NE(s.jointMapJson.find("\"r_knee\": \"leg_joint_R_2\""), std::string::npos);
    EXPECT_EQ(readFileLimited(request.saveJointMap, 1 << 20), s.jointMapJson);

    ExportRequest named = request;
    named.character = namedFile.string();
    named.output = (dir / "named_clip.bvh").string();
    named.saveJointMap.clear();
    exportMotion(clip, nullptr, named);
    // Same skeleton, same motion: the BVH files differ only in the bone names.
    const BvhClip a = readBvh(request.output), b = readBvh(named.output);
    ASSERT_EQ(a.joints.size(), b.joints.size());
    ASSERT_EQ(a.motion.size(), b.motion.size());
    ASSERT_GT(a.frames, 10);
    for (size_t i = 0; i < a.motion.size(); ++i) ASSERT_NEAR(a.motion[i], b.motion[i], 1e-4) << i;

    // The saved map, edited by hand, is what --joint-map reads.
    ExportRequest again = request;
    again.jointMap = request.saveJointMap;
    again.saveJointMap.clear();
    again.output = (dir / "again_clip.bvh").string();
    const ExportSummary t = exportMotion(clip, nullptr, again);
    EXPECT_FALSE(t.automaticJointMap);
    EXPECT_EQ(t.jointMapJson, s.jointMapJson);
}

TEST(ExportPipeline, RefusedExportsWriteNothing) {
    const fs::path dir = test::scratchDir("export_pipeline_refused");
    const JointClip clip = walkingRestPose();
    ExportRequest request;
    request.output = (dir / "clip.fbx").string();
    EXPECT_THROW(exportMotion(clip, nullptr, request), std::runtime_error);
    request.output = (dir / "clip.bvh").string();
    request.footLock = true;  // needs the features' foot contacts
    EXPECT_THROW(exportMotion(clip, nullptr, request), std::runtime_error);
    const Character smpl = resolveCharacter("builtin:smpl");
    EXPECT_THROW(writeExportedAnimation((dir / "clip.fbx").string(), smpl,
                                        restAnimation(smpl.skeleton, 2, kFps)),
                 std::runtime_error);
    EXPECT_TRUE(fs::is_empty(dir));
}

}  // namespace
}  // namespace come
