// Characters through Assimp: the mannequin written as COLLADA and FBX by Assimp's own exporters
// loads back with the same skeleton and retargets; damaged files are errors, not crashes.
#include <gtest/gtest.h>

#include <fstream>

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>

#include "come/skeleton/character_assimp.hpp"
#include "come/skeleton/glb_export.hpp"
#include "come/skeleton/joint_map.hpp"
#include "come/skeleton/mannequin.hpp"
#include "support/expect_error.hpp"
#include "support/shared_dir.hpp"

namespace come {
namespace {

// Writes the mannequin as GLB and has Assimp convert it to `format` ("collada", "fbxa"). ASCII
// FBX: the binary FBX that Assimp 5.2 writes is rejected by its own reader ("block offset is out
// of range"), an exporter bug, not a loader one.
std::string convertedMannequin(const std::filesystem::path& dir, const std::string& format,
                               const std::string& ext) {
    const std::string glb = (dir / "mannequin.glb").string();
    writeGlb(glb, makeMannequin(), nullptr);
    Assimp::Importer importer;
    const aiScene* scene = importer.ReadFile(glb, 0);
    EXPECT_NE(scene, nullptr) << importer.GetErrorString();
    const std::string out = (dir / ("mannequin." + ext)).string();
    Assimp::Exporter exporter;
    EXPECT_EQ(exporter.Export(scene, format, out), AI_SUCCESS) << exporter.GetErrorString();
    return out;
}

void expectSameSkeletonPositions(const Character& loaded) {
    const Skeleton reference = smplSkeleton();
    const auto want = reference.restGlobals();
    const auto got = loaded.skeleton.restGlobals();
    for (size_t j = 0; j < reference.bones.size(); ++j) {
        const int b = loaded.skeleton.find(reference.bones[j].name);
        ASSERT_GE(b, 0) << reference.bones[j].name;
        EXPECT_LT(glm::distance(glm::vec3(want[j][3]), glm::vec3(got[b][3])), 1e-4f)
            << reference.bones[j].name;
    }
    const JointMap map = autoJointMap(loaded.skeleton, loaded.name);
    for (int j = 0; j < kNumJoints; ++j)
        EXPECT_EQ(loaded.skeleton.bones[map.bone[j]].name, smplBoneName(j));
    ASSERT_FALSE(loaded.meshes.empty());
    size_t vertices = 0;
    for (const auto& m : loaded.meshes) vertices += m.positions.size();
    EXPECT_GT(vertices, 100u);
}

TEST(AssimpCharacter, Collada) {
    const auto dir = test::scratchDir("dae");
    const Character c = loadCharacter(convertedMannequin(dir, "collada", "dae"));
    expectSameSkeletonPositions(c);
}

TEST(AssimpCharacter, Fbx) {
    const auto dir = test::scratchDir("fbx");
    const Character c = loadCharacter(convertedMannequin(dir, "fbxa", "fbx"));
    expectSameSkeletonPositions(c);
}

TEST(AssimpCharacter, DamagedFilesAreErrors) {
    const auto dir = test::scratchDir("damaged");
    const std::string dae = convertedMannequin(dir, "collada", "dae");
    const std::string fbx = convertedMannequin(dir, "fbxa", "fbx");
    auto bytes = [](const std::string& p) {
        std::ifstream in(p, std::ios::binary);
        return std::string(std::istreambuf_iterator<char>(in), {});
    };
    auto write = [](const std::filesystem::path& p, const std::string& s) {
        std::ofstream(p, std::ios::binary) << s;
        return p.string();
    };
    const std::string daeBytes = bytes(dae), fbxBytes = bytes(fbx);
    const std::vector<std::string> damaged = {
        write(dir / "half.dae", daeBytes.substr(0, daeBytes.size() / 2)),
        write(dir / "empty.fbx", ""),
        write(dir / "garbage.fbx", std::string(4096, '\x7f')),
        write(dir / "text.dae", "<COLLADA><library_nodes><node id='a'>"),
        write(dir / "header-only.fbx", fbxBytes.substr(0, 27)),
    };
    for (const std::string& path : damaged) {
        try {
            loadCharacterAssimp(path);
            ADD_FAILURE() << path << " loaded";
        } catch (const std::runtime_error& e) {
            EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
        }
    }
    test::expectThrowNaming([&] { loadCharacterAssimp((dir / "missing.fbx").string()); },
                            "missing.fbx");
}

}  // namespace
}  // namespace come
