// exportMotion is retargetForExport then writeExportedAnimation: the two halves write the same
// file, the format comes from the extension alone, and a refused export writes nothing.
#include "come/skeleton/export_clip.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>
#include <string>

#include "come/skeleton/atomic_file.hpp"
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
