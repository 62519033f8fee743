// `come features` and `come joints` on the HumanML3D reference files.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>

#include "come/skeleton/features.hpp"
#include "come/skeleton/npy.hpp"
#include "support/shared_dir.hpp"

namespace {

std::string comeBinary() {
    // COME_BIN_DIR when set, else this build tree's bin/ (come_cli is a build dependency).
    const char* dir = std::getenv("COME_BIN_DIR");
    const std::filesystem::path bin =
        dir ? std::filesystem::path(dir) : come::test::binaryDir() / "bin";
    return (bin / "come").string();
}

int run(const std::string& args) {
    return std::system((comeBinary() + " " + args + " > /dev/null 2>&1").c_str());
}

double maxDiff(const std::vector<float>& a, const std::vector<float>& b) {
    EXPECT_EQ(a.size(), b.size());
    double m = 0;
    for (size_t i = 0; i < std::min(a.size(), b.size()); ++i)
        m = std::max(m, std::fabs(double(a[i]) - double(b[i])));
    return m;
}

class HumanML3DCli : public ::testing::Test {
  protected:
    void SetUp() override {
        // come_cli is a build dependency of this test, so a missing tool is a failure.
        if (!std::filesystem::exists(comeBinary())) FAIL() << comeBinary() << " not found";
    }
};

TEST_F(HumanML3DCli, JointsViaRicReproducesNewJoints) {
    COME_REQUIRE_SHARED(vecs, "data/humanml3d-reference/new_joint_vecs/012314.npy");
    COME_REQUIRE_SHARED(joints, "data/humanml3d-reference/new_joints/012314.npy");
    const auto out = come::test::scratchDir("cli_joints") / "joints.npy";
    ASSERT_EQ(run("joints --features " + vecs.string() + " --out " + out.string()), 0);
    const come::NpyArray got = come::readNpy(out), want = come::readNpy(joints);
    EXPECT_EQ(got.shape, want.shape);
    EXPECT_LE(maxDiff(got.data, want.data), 1e-5);
    // The library and the tool agree exactly.
    const come::JointClip lib = come::jointsFromFeatures(come::readFeatureClip(vecs));
    EXPECT_EQ(come::readJointClip(out).positions, lib.positions);

    const auto rot = out.parent_path() / "rot.npy";
    ASSERT_EQ(run("joints --via rotations --features " + vecs.string() + " --out " + rot.string()),
              0);
    EXPECT_EQ(come::readJointClip(rot).positions,
              come::jointsFromRotations(come::readFeatureClip(vecs)).positions);
}

TEST_F(HumanML3DCli, FeaturesMatchHumanML3DProcessing) {
    COME_REQUIRE_SHARED(joints, "data/humanml3d-reference/new_joints/012314.npy");
    COME_REQUIRE_SHARED(expected, "data/humanml3d-reference/features_from_new_joints_012314.npy");
    const auto out = come::test::scratchDir("cli_features") / "features.npy";
    ASSERT_EQ(run("features --joints " + joints.string() + " --out " + out.string()), 0);
    const come::NpyArray got = come::readNpy(out), want = come::readNpy(expected);
    EXPECT_EQ(got.shape, want.shape);
    EXPECT_LE(maxDiff(got.data, want.data), 1e-2);
    EXPECT_EQ(come::readFeatureClip(out).values,
              come::featuresFromJoints(come::readJointClip(joints)).values);
}

TEST_F(HumanML3DCli, BadInputsFailCleanly) {
    COME_REQUIRE_SHARED(vecs, "data/humanml3d-reference/new_joint_vecs/012314.npy");
    const auto dir = come::test::scratchDir("cli_bad");
    // Features given where joints are expected: a clear error, exit 1, no output file.
    EXPECT_EQ(WEXITSTATUS(
                  run("features --joints " + vecs.string() + " --out " + (dir / "x.npy").string())),
              1);
    EXPECT_FALSE(std::filesystem::exists(dir / "x.npy"));
    EXPECT_EQ(WEXITSTATUS(run("joints --via euler --features " + vecs.string() + " --out " +
                              (dir / "y.npy").string())),
              2);
    EXPECT_EQ(WEXITSTATUS(run("joints --features " + vecs.string())), 2);
}

}  // namespace
