// .npy parsing of the real reference files, and byte-level corruptions of one.
#include <gtest/gtest.h>

#include <random>
#include <stdexcept>

#include "come/skeleton/atomic_file.hpp"
#include "come/skeleton/npy.hpp"
#include "support/shared_dir.hpp"

namespace {

TEST(NpyReference, ReadsTheReferenceFiles) {
    COME_REQUIRE_SHARED(joints, "data/humanml3d-reference/new_joints/012314.npy");
    const come::NpyArray a = come::readNpy(joints);
    EXPECT_EQ(a.shape, (std::vector<int64_t>{170, 22, 3}));
    EXPECT_EQ(a.data.size(), 170u * 22 * 3);
    const come::JointClip clip = come::jointClipFromNpy(a, joints.string());
    EXPECT_EQ(clip.frames, 170);
    EXPECT_THROW(come::featureClipFromNpy(a, joints.string()), std::runtime_error);
}

TEST(NpyReference, WritesByteIdenticalFiles) {
    COME_REQUIRE_SHARED(vecs, "data/humanml3d-reference/new_joint_vecs/012314.npy");
    const std::string original = come::readFileLimited(vecs, 1 << 24);
    const auto out = come::test::scratchDir("npy_identical") / "copy.npy";
    come::writeFeatureClip(out, come::readFeatureClip(vecs));
    EXPECT_EQ(come::readFileLimited(out, 1 << 24), original);
}

TEST(NpyReference, CorruptionsNeverCrash) {
    COME_REQUIRE_SHARED(path, "data/humanml3d-reference/Mean.npy");
    const std::string original = come::readFileLimited(path, 1 << 20);
    std::mt19937 rng(1234);
    int rejected = 0;
    for (int trial = 0; trial < 3000; ++trial) {
        std::string bytes = original;
        const int edits = 1 + static_cast<int>(rng() % 4);
        for (int e = 0; e < edits; ++e) {
            // Mostly the header, where the structure lives.
            const size_t limit =
                (rng() % 4 == 0) ? bytes.size() : std::min<size_t>(128, bytes.size());
            bytes[rng() % limit] = static_cast<char>(rng() % 256);
        }
        if (rng() % 5 == 0) bytes.resize(rng() % bytes.size());
        try {
            const come::NpyArray a = come::parseNpy(bytes, "corrupt");
            size_t n = 1;
            for (int64_t d : a.shape) n *= static_cast<size_t>(d);
            EXPECT_EQ(n, a.data.size());
        } catch (const std::runtime_error&) {
            ++rejected;
        }
    }
    EXPECT_GT(rejected, 100);
}

}  // namespace
