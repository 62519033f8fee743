// HumanML3D's representation checked number for number against the reference files of the
// public HumanML3D repository (../shared/data/humanml3d-reference).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "come/skeleton/features.hpp"
#include "come/skeleton/mirror.hpp"
#include "come/skeleton/normalization.hpp"
#include "come/skeleton/npy.hpp"
#include "come/skeleton/target_skeleton.hpp"
#include "support/shared_dir.hpp"

namespace {

constexpr const char* kRef = "data/humanml3d-reference/";

struct Diff {
    double mean = 0, max = 0;
};

Diff diffJoints(const come::JointClip& a, const come::JointClip& b) {
    EXPECT_EQ(a.frames, b.frames);
    Diff d;
    const size_t n = std::min(a.positions.size(), b.positions.size());
    for (size_t i = 0; i < n; ++i)
        for (int k = 0; k < 3; ++k) {
            const double e = std::fabs(double(a.positions[i][k]) - double(b.positions[i][k]));
            d.mean += e;
            d.max = std::max(d.max, e);
        }
    d.mean /= double(n * 3);
    return d;
}

// Over the first `frames` rows and the columns [begin, end).
Diff diffFeatures(const come::FeatureClip& a, const come::FeatureClip& b, int frames, int begin = 0,
                  int end = come::kFeatureDim) {
    Diff d;
    for (int t = 0; t < frames; ++t)
        for (int k = begin; k < end; ++k) {
            const double e = std::fabs(double(a.frame(t)[k]) - double(b.frame(t)[k]));
            d.mean += e;
            d.max = std::max(d.max, e);
        }
    d.mean /= double(frames) * (end - begin);
    return d;
}

TEST(HumanML3DReference, RicRecoveryReproducesNewJoints) {
    COME_REQUIRE_SHARED(vecs, std::string(kRef) + "new_joint_vecs/012314.npy");
    COME_REQUIRE_SHARED(joints, std::string(kRef) + "new_joints/012314.npy");
    const come::JointClip recovered = come::jointsFromFeatures(come::readFeatureClip(vecs));
    const Diff d = diffJoints(recovered, come::readJointClip(joints));
    std::printf("recover_from_ric vs new_joints: mean %.3g max %.3g\n", d.mean, d.max);
    EXPECT_LE(d.max, 1e-5);
}

TEST(HumanML3DReference, FeaturesFromJointsMatchHumanML3DProcessing) {
    COME_REQUIRE_SHARED(joints, std::string(kRef) + "new_joints/012314.npy");
    COME_REQUIRE_SHARED(expected, std::string(kRef) + "features_from_new_joints_012314.npy");
    const come::FeatureClip want = come::readFeatureClip(expected);
    const come::FeatureClip got = come::featuresFromJoints(come::readJointClip(joints));
    ASSERT_EQ(got.frames, want.frames);
    const Diff all = diffFeatures(got, want, want.frames);
    std::printf("featuresFromJoints vs HumanML3D: mean %.3g max %.3g\n", all.mean, all.max);
    const char* names[7] = {"root yaw vel", "root lin vel", "root height",  "ric",
                            "rot6d",        "local vel",    "foot contacts"};
    for (int g = 0; g < 7; ++g) {
        const auto [start, count] = come::columns::kGroups[g];
        const Diff d = diffFeatures(got, want, want.frames, start, start + count);
        std::printf("  %-14s mean %.3g max %.3g\n", names[g], d.mean, d.max);
    }
    EXPECT_LE(all.mean, 1e-4);  // the acceptance numbers
    EXPECT_LE(all.max, 1e-2);
    // Measured: mean 9.9e-8, max 6.4e-6 (float32 rounding in the rotation columns); keep it.
    EXPECT_LE(all.mean, 1e-6);
    EXPECT_LE(all.max, 1e-4);
    for (int t = 0; t < want.frames; ++t) {
        EXPECT_EQ(got.frame(t)[come::columns::kRootHeight],
                  want.frame(t)[come::columns::kRootHeight])
            << "root height, frame " << t;
        for (int k = 0; k < 4; ++k)
            EXPECT_EQ(got.frame(t)[come::columns::kFootContacts + k],
                      want.frame(t)[come::columns::kFootContacts + k])
                << "foot contact " << k << ", frame " << t;
    }
}

TEST(HumanML3DReference, RotationRecoveryIsCloseToNewJoints) {
    COME_REQUIRE_SHARED(vecs, std::string(kRef) + "new_joint_vecs/012314.npy");
    COME_REQUIRE_SHARED(joints, std::string(kRef) + "new_joints/012314.npy");
    const come::JointClip viaRot = come::jointsFromRotations(come::readFeatureClip(vecs));
    const Diff d = diffJoints(viaRot, come::readJointClip(joints));
    std::printf("recover_from_rot vs new_joints: mean %.3g max %.3g\n", d.mean, d.max);
    // Measured: mean 1.1e-7, max 1.55e-6. The target skeleton was measured on this very clip
    // and the root rotation cancels inside FK (each chain starts with R * inv(R) * bone), so
    // FK through the 6D rotations is exact up to float32 rounding; 1e-5 leaves margin for it
    // while a wrong 6D layout, chain order or root yaw sign would be off by centimetres.
    EXPECT_LE(d.mean, 1e-6);
    EXPECT_LE(d.max, 1e-5);
}

TEST(HumanML3DReference, RoundTripFeaturesJointsFeatures) {
    COME_REQUIRE_SHARED(vecs, std::string(kRef) + "new_joint_vecs/012314.npy");
    const come::FeatureClip original = come::readFeatureClip(vecs);
    const come::FeatureClip again = come::featuresFromJoints(come::jointsFromFeatures(original));
    ASSERT_EQ(again.frames, original.frames - 1);
    const Diff d = diffFeatures(again, original, again.frames);
    std::printf("features->joints->features: mean %.3g max %.3g\n", d.mean, d.max);
    // Measured: mean 8.6e-5, max 0.0132, exactly HumanML3D's own figures for re-processing its
    // recovered joints (IK on rounded positions moves some rotation columns).
    EXPECT_LE(d.mean, 1e-4);
    EXPECT_LE(d.max, 2e-2);
    const auto [h, hc] = come::columns::kGroups[2];
    EXPECT_LE(diffFeatures(again, original, again.frames, h, h + hc).max, 1e-6);
}

TEST(HumanML3DReference, TargetOffsetsEqualTheReferenceFile) {
    COME_REQUIRE_SHARED(path, std::string(kRef) + "target_offsets.npy");
    const come::NpyArray a = come::readNpy(path);
    ASSERT_EQ(a.shape, (std::vector<int64_t>{22, 3}));
    const come::SkeletonOffsets& o = come::humanml3dTargetOffsets();
    for (int j = 0; j < come::kNumJoints; ++j)
        for (int k = 0; k < 3; ++k) EXPECT_EQ(o[j][k], a.data[3 * j + k]) << "joint " << j;
}

TEST(HumanML3DReference, MirrorTwiceIsIdentity) {
    COME_REQUIRE_SHARED(vecs, std::string(kRef) + "new_joint_vecs/012314.npy");
    const come::FeatureClip f = come::readFeatureClip(vecs);
    const come::FeatureClip twice = come::mirrorFeatures(come::mirrorFeatures(f));
    EXPECT_EQ(twice.values, f.values);
    const come::JointClip j = come::jointsFromFeatures(f);
    const come::JointClip jt = come::mirrorJoints(come::mirrorJoints(j));
    EXPECT_EQ(jt.positions, j.positions);
    // A mirror must change something (guards against an identity implementation).
    EXPECT_NE(come::mirrorFeatures(f).values, f.values);
}

TEST(HumanML3DReference, MirrorFeaturesMatchesFeaturesOfMirroredJoints) {
    COME_REQUIRE_SHARED(joints, std::string(kRef) + "new_joints/012314.npy");
    const come::JointClip j = come::readJointClip(joints);
    const come::FeatureClip direct = come::mirrorFeatures(come::featuresFromJoints(j));
    const come::FeatureClip viaJoints = come::featuresFromJoints(come::mirrorJoints(j));
    ASSERT_EQ(direct.frames, viaJoints.frames);
    const Diff all = diffFeatures(direct, viaJoints, direct.frames);
    std::printf("mirrorFeatures vs features(mirrorJoints): mean %.3g max %.3g\n", all.mean,
                all.max);
    // With HumanML3D's own target skeleton the two differ: its left and right bones differ by
    // up to 7 mm, and the facing direction its IK uses (hip and shoulder vectors summed with
    // opposite signs, a small difference) is sensitive to that, e.g. in the fast turn near
    // frame 24. Measured: mean 3.1e-3, max 0.125 (rotations), one foot contact flip.
    const char* names[7] = {"root yaw vel", "root lin vel", "root height",  "ric",
                            "rot6d",        "local vel",    "foot contacts"};
    for (int g = 0; g < 7; ++g) {
        const auto [start, count] = come::columns::kGroups[g];
        const Diff d = diffFeatures(direct, viaJoints, direct.frames, start, start + count);
        std::printf("mirror consistency %-14s mean %.3g max %.3g\n", names[g], d.mean, d.max);
    }
    EXPECT_LE(all.mean, 6e-3);
    // On a left/right-symmetric target skeleton the mirror commutes with the processing up to
    // the leg-length scale (HumanML3D measures it on the right leg only). Measured: max 2.45e-3,
    // contacts identical; a wrong sign or swap in mirrorFeatures gives errors above 0.1.
    come::SkeletonOffsets symmetric = come::humanml3dTargetOffsets();
    for (int k = 0; k < come::kNumJoints; ++k) {
        const int m = come::kMirrorJoint[k];
        if (m <= k) continue;
        const float len = 0.5f * (glm::length(symmetric[k]) + glm::length(symmetric[m]));
        symmetric[k] = glm::normalize(symmetric[k]) * len;
        symmetric[m] = glm::normalize(symmetric[m]) * len;
    }
    come::JointsToFeaturesOptions options;
    options.targetOffsets = &symmetric;
    const come::FeatureClip symDirect = come::mirrorFeatures(come::featuresFromJoints(j, options));
    const come::FeatureClip symVia = come::featuresFromJoints(come::mirrorJoints(j), options);
    const Diff sym = diffFeatures(symDirect, symVia, symDirect.frames);
    std::printf("mirror consistency, symmetric target: mean %.3g max %.3g\n", sym.mean, sym.max);
    EXPECT_LE(sym.max, 5e-3);
    // Joint positions of the recovered clips agree once the bone-length difference is allowed.
    const come::JointClip a = come::jointsFromFeatures(direct);
    const come::JointClip b =
        come::mirrorJoints(come::jointsFromFeatures(come::featuresFromJoints(j)));
    const Diff dj = diffJoints(a, b);
    std::printf("jointsFromFeatures(mirrorFeatures) vs mirrorJoints: mean %.3g max %.3g\n", dj.mean,
                dj.max);
    EXPECT_LE(dj.max, 1e-5);
}

TEST(HumanML3DReference, PublishedNormalizationStatsHaveTheGroupStructure) {
    COME_REQUIRE_SHARED(mean, std::string(kRef) + "Mean.npy");
    COME_REQUIRE_SHARED(stdev, std::string(kRef) + "Std.npy");
    const come::NormalizationStats s = come::loadNormalizationStats(mean, stdev);
    ASSERT_EQ(s.mean.size(), 263u);
    ASSERT_EQ(s.std.size(), 263u);
    for (const auto& [start, count] : come::columns::kGroups)
        for (int k = start; k < start + count; ++k)
            EXPECT_EQ(s.std[k], s.std[start]) << "column " << k << " of group at " << start;
    // The groups really differ (the check above is not vacuous).
    EXPECT_NE(s.std[come::columns::kJointPositions], s.std[come::columns::kJointRotations]);
    // Normalising with them and back is the identity to rounding.
    COME_REQUIRE_SHARED(vecs, std::string(kRef) + "new_joint_vecs/012314.npy");
    come::FeatureClip f = come::readFeatureClip(vecs);
    const come::FeatureClip original = f;
    come::normalize(f, s);
    EXPECT_GT(diffFeatures(f, original, f.frames).mean, 1e-3);
    come::denormalize(f, s);
    EXPECT_LE(diffFeatures(f, original, f.frames).max, 1e-5);
}

}  // namespace
