// Exported GLB and BVH files: the Khronos validator (skipped where it is not installed, required
// under CI=true), reloads with Assimp and with the project's own readers (joint positions within
// 1 mm), frame rates, the CLI.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>

#include "come/skeleton/bvh.hpp"
#include "come/skeleton/bvh_export.hpp"
#include "come/skeleton/character_assimp.hpp"
#include "come/skeleton/character_gltf.hpp"
#include "come/skeleton/export_clip.hpp"
#include "come/skeleton/features.hpp"
#include "come/skeleton/glb_export.hpp"
#include "come/skeleton/joint_map.hpp"
#include "come/skeleton/mannequin.hpp"
#include "come/skeleton/npy.hpp"
#include "come/skeleton/resample.hpp"
#include "support/independent_checker.hpp"
#include "support/shared_dir.hpp"
#include "test_rigs.hpp"

namespace come {
namespace {

constexpr const char* kClip = "data/humanml3d-reference/new_joint_vecs/012314.npy";

struct Exported {
    Character character;
    Animation animation;  // as written (after resampling)
    float unitsPerMm = 0.0f;
};

Exported retargeted(Character character, float fps, bool inPlace, float unitsPerMetre) {
    const auto shared = test::sharedDir();
    const FeatureClip features = readFeatureClip(*shared / kClip);
    RetargetInput input;
    input.joints = jointsFromFeatures(features);
    RetargetOptions options;
    options.inPlace = inPlace;
    const JointMap map = autoJointMap(character.skeleton, "test character");
    RetargetResult r = retarget(character.skeleton, map, input, options);
    Animation a = fps == 20.0f ? r.animation : resampleAnimation(r.animation, fps);
    return {std::move(character), std::move(a), unitsPerMetre / 1000.0f};
}

// Largest distance between two position sets at every frame, bones matched by name.
double maxPositionDifference(const Skeleton& ours, const Animation& a, const Skeleton& theirs,
                             const Animation& b, int* compared = nullptr) {
    double worst = 0.0;
    int n = 0;
    EXPECT_EQ(a.frames, b.frames);
    const int frames = std::min(a.frames, b.frames);
    for (int f = 0; f < frames; ++f) {
        const auto p = animationGlobalPositions(ours, a, f);
        const auto q = animationGlobalPositions(theirs, b, f);
        for (size_t i = 0; i < ours.bones.size(); ++i) {
            const int j = theirs.find(ours.bones[i].name);
            if (j < 0) continue;
            worst = std::max(worst, static_cast<double>(glm::distance(p[i], q[j])));
            ++n;
        }
    }
    if (compared) *compared = n;
    return worst;
}

// What the validator script said about one file; `available` is false (and `output` says why)
// when node or the gltf-validator package is missing.
struct ValidatorRun {
    bool available = false;
    std::string output;
    int errors = -1;
    int status = -1;
};

ValidatorRun runValidator(const std::string& file) {
    ValidatorRun run;
    if (std::system("node --version > /dev/null 2>&1") != 0) {
        run.output = "node not found (tools/setup.sh --with-test-tools installs Node.js)";
        return run;
    }
    const std::string log = file + ".validator.txt";
    const std::string cmd =
        "node '" COME_GLTF_VALIDATOR_SCRIPT "' '" + file + "' > '" + log + "' 2>&1";
    run.status = std::system(cmd.c_str());
    std::ifstream in(log);
    run.output.assign(std::istreambuf_iterator<char>(in), {});
    run.available = run.output.find("not installed") == std::string::npos;
    std::sscanf(run.output.c_str(), "errors %d", &run.errors);
    return run;
}

struct Case {
    const char* name;
    Character (*make)();
    float unitsPerMetre;
};

Character mannequin() {
    return makeMannequin();
}
Character mixamo() {
    Character c;
    c.name = "mixamo-named";
    c.skeleton = test::mixamoNamedSkeleton();
    return c;
}
Character bandai() {
    Character c;
    c.name = "bandai";
    c.skeleton = bandaiSkeleton();
    return c;
}

const Case kCases[] = {
    {"mannequin", mannequin, 1.0f}, {"mixamo", mixamo, 1.0f}, {"bandai", bandai, 100.0f}};

// The GLB of one case at one rate (in place at 30 fps), written to `dir`.
std::string writeCaseGlb(const std::filesystem::path& dir, const Case& c, float fps, Exported& e) {
    e = retargeted(c.make(), fps, fps == 30.0f, c.unitsPerMetre);
    const std::string file =
        (dir / (std::string(c.name) + "_" + std::to_string(int(fps)) + ".glb")).string();
    writeGlb(file, e.character, &e.animation);
    return file;
}

constexpr float kRates[] = {20.0f, 30.0f, 60.0f};

TEST(ExportGlb, KhronosValidatorFindsNoErrors) {
    COME_REQUIRE_SHARED(clip, kClip);
    const auto dir = test::scratchDir("glb_validator");
    int validated = 0;
    for (const Case& c : kCases)
        for (float fps : kRates) {
            Exported e;
            const std::string file = writeCaseGlb(dir, c, fps, e);
            const ValidatorRun run = runValidator(file);
            COME_REQUIRE_CHECKER(run.available, "the Khronos glTF validator: " + run.output);
            EXPECT_EQ(run.errors, 0) << file << "\n" << run.output;
            EXPECT_EQ(run.status, 0) << file << "\n" << run.output;
            std::printf("[validator] %s: %s", file.c_str(),
                        run.output.substr(0, run.output.find('\n') + 1).c_str());
            ++validated;
        }
    EXPECT_EQ(validated, 9);
}

TEST(ExportGlb, ReloadsWithOwnReaderAndAssimp) {
    COME_REQUIRE_SHARED(clip, kClip);
    const auto dir = test::scratchDir("glb");
    for (const Case& c : kCases)
        for (float fps : kRates) {
            Exported e;
            const std::string file = writeCaseGlb(dir, c, fps, e);
            // Our own reader.
            const GltfAnimated own = loadAnimatedGltf(file, fps);
            int n = 0;
            const double d1 = maxPositionDifference(e.character.skeleton, e.animation,
                                                    own.character.skeleton, own.animation, &n);
            EXPECT_EQ(n, e.animation.frames * static_cast<int>(e.character.skeleton.bones.size()));
            EXPECT_LT(d1, e.unitsPerMm) << file;
            // Assimp.
            const AssimpAnimated other = loadAnimatedAssimp(file, fps);
            const double d2 = maxPositionDifference(e.character.skeleton, e.animation,
                                                    other.character.skeleton, other.animation, &n);
            EXPECT_GT(n, 0);
            EXPECT_LT(d2, e.unitsPerMm) << file;
            std::printf("[glb] %-9s %2.0f fps %4d frames: own reader %.4f mm, Assimp %.4f mm\n",
                        c.name, fps, e.animation.frames, d1 / e.unitsPerMm, d2 / e.unitsPerMm);
            if (c.make == mannequin) {
                ASSERT_EQ(own.character.meshes.size(), 1u);
                ASSERT_FALSE(other.character.meshes.empty());
            }
        }
}

TEST(ExportBvh, ReloadsWithOwnReaderAndAssimp) {
    COME_REQUIRE_SHARED(clip, kClip);
    const auto dir = test::scratchDir("bvh");
    for (const Case& c : kCases)
        for (float fps : {20.0f, 30.0f, 60.0f}) {
            const Exported e = retargeted(c.make(), fps, false, c.unitsPerMetre);
            const std::string file =
                (dir / (std::string(c.name) + "_" + std::to_string(int(fps)) + ".bvh")).string();
            writeAnimationBvh(file, e.character.skeleton, e.animation);
            const BvhClip bvh = readBvh(file);
            ASSERT_EQ(bvh.frames, e.animation.frames);
            EXPECT_NEAR(bvh.frameTime, 1.0 / fps, 1e-6);
            EXPECT_EQ(bvh.frames, resampledFrameCount(170, 20.0f, fps));
            double own = 0.0;
            for (int f = 0; f < bvh.frames; ++f) {
                const auto p = bvhGlobalPositions(bvh, f);
                const auto q = animationGlobalPositions(e.character.skeleton, e.animation, f);
                for (size_t j = 0; j < bvh.joints.size(); ++j) {
                    const int b = e.character.skeleton.find(bvh.joints[j].name);
                    ASSERT_GE(b, 0) << bvh.joints[j].name;
                    own = std::max(own, static_cast<double>(glm::distance(p[j], q[b])));
                }
            }
            EXPECT_LT(own, e.unitsPerMm) << file;
            const AssimpAnimated other = loadAnimatedAssimp(file, fps);
            int n = 0;
            const double assimp = maxPositionDifference(
                e.character.skeleton, e.animation, other.character.skeleton, other.animation, &n);
            EXPECT_GE(n, e.animation.frames * static_cast<int>(e.character.skeleton.bones.size()));
            EXPECT_LT(assimp, e.unitsPerMm) << file;
            std::printf("[bvh] %-9s %2.0f fps %4d frames: own reader %.4f mm, Assimp %.4f mm\n",
                        c.name, fps, bvh.frames, own / e.unitsPerMm, assimp / e.unitsPerMm);
        }
}

TEST(ExportBvh, SmplSkeletonReproducesTheClip) {
    COME_REQUIRE_SHARED(clip, kClip);
    const auto dir = test::scratchDir("smpl");
    ExportRequest request;
    request.input = clip.string();
    request.output = (dir / "clip.bvh").string();
    const ExportSummary s = exportClip(request);
    EXPECT_EQ(s.character, "builtin:smpl");
    const BvhClip bvh = readBvh(request.output);
    const JointClip joints = jointsFromFeatures(readFeatureClip(clip));
    ASSERT_EQ(bvh.frames, joints.frames);
    double worst = 0.0;
    for (int f = 0; f < bvh.frames; ++f) {
        const auto p = bvhGlobalPositions(bvh, f);
        for (int j = 0; j < kNumJoints; ++j) {
            const int b = bvh.findJoint(smplBoneName(j));
            ASSERT_GE(b, 0);
            worst = std::max(worst, static_cast<double>(glm::distance(p[b], joints.at(f, j))));
        }
    }
    std::printf("[bvh smpl] max joint error vs the clip %.4f mm\n", worst * 1000);
    EXPECT_LT(worst, 0.001);
}

TEST(ExportCli, WritesGlbAndBvh) {
    COME_REQUIRE_SHARED(clip, kClip);
    const char* bin = std::getenv("COME_BIN_DIR");
    const std::string come =
        ((bin && *bin) ? std::filesystem::path(bin) : test::binaryDir() / "bin").string() + "/come";
    if (!std::filesystem::exists(come)) FAIL() << come << " not built";
    const auto dir = test::scratchDir("cli");
    const std::string glb = (dir / "out.glb").string(), bvh = (dir / "out.bvh").string();
    EXPECT_EQ(std::system((come + " export --in '" + clip.string() + "' --out '" + glb +
                           "' --fps 30 --in-place --foot-lock > /dev/null")
                              .c_str()),
              0);
    EXPECT_EQ(std::system((come + " export --in '" + clip.string() +
                           "' --character builtin:bandai --out '" + bvh + "' --fps 60 > /dev/null")
                              .c_str()),
              0);
    const GltfAnimated g = loadAnimatedGltf(glb, 30.0f);
    EXPECT_EQ(g.animation.frames, resampledFrameCount(170, 20, 30));
    EXPECT_EQ(readBvh(bvh).frames, resampledFrameCount(170, 20, 60));
    // Bad usage fails cleanly, and leaves no output behind.
    const std::string bad = (dir / "bad.glb").string();
    EXPECT_NE(std::system((come + " export --in '" + clip.string() + "' --out '" + bad +
                           "' --fps 25 2> /dev/null")
                              .c_str()),
              0);
    EXPECT_NE(
        std::system(
            (come + " export --in /nonexistent.npy --out '" + bad + "' 2> /dev/null").c_str()),
        0);
    EXPECT_FALSE(std::filesystem::exists(bad));
}

}  // namespace
}  // namespace come
