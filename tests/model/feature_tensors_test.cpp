// Feature clips to and from tensors (tensor/feature_tensors) and clip windows
// (clipWindow): values and frames are where they were, any floating type and padded
// rows convert, and impossible rows, frame counts and windows are errors, not reads past the end.
#include <gtest/gtest.h>

#include <stdexcept>

#include "come/skeleton/clip_window.hpp"
#include "tensor/feature_tensors.hpp"

using namespace come;

TEST(FeatureTensors, RowsOfABatchBecomeClipsAndBack) {
    const auto batch =
        torch::arange(2 * 5 * kFeatureDim, torch::kFloat32).reshape({2, 5, kFeatureDim});
    FeatureClip clip = featureClipOf(batch, 1, 3);
    ASSERT_EQ(clip.frames, 3);
    EXPECT_EQ(clip.frame(0)[0], float(5 * kFeatureDim));  // row 1 starts after row 0's 5 frames
    EXPECT_EQ(clip.frame(2)[kFeatureDim - 1], batch[1][2][kFeatureDim - 1].item<float>());
    const FeatureClip half = featureClipOf(batch.to(torch::kHalf), 0, 5);  // float16 converts
    EXPECT_EQ(half.frame(4)[7], batch[0][4][7].to(torch::kHalf).item<float>());

    const torch::Tensor back = featureTensorOf(clip);
    EXPECT_EQ(back.sizes(), (torch::IntArrayRef{1, 3, kFeatureDim}));
    EXPECT_TRUE(torch::equal(back[0], batch[1].narrow(0, 0, 3)));
    clip.values[0] = -1.0f;  // a copy, not a view of the clip
    EXPECT_NE(back[0][0][0].item<float>(), -1.0f);

    EXPECT_THROW(featureClipOf(batch, 2, 3), std::invalid_argument);
    EXPECT_THROW(featureClipOf(batch, 0, 6), std::invalid_argument);
    EXPECT_THROW(featureClipOf(batch.narrow(2, 0, 10), 0, 3), std::invalid_argument);
}

TEST(FeatureTensors, WindowsCutFramesAndRefuseTheOutside) {
    FeatureClip clip(6);
    for (size_t i = 0; i < clip.values.size(); ++i) clip.values[i] = float(i);
    const FeatureClip w = clipWindow(clip, 2, 3);
    ASSERT_EQ(w.frames, 3);
    EXPECT_EQ(w.frame(0)[0], float(2 * kFeatureDim));
    EXPECT_EQ(w.frame(2)[kFeatureDim - 1], float(5 * kFeatureDim - 1));
    EXPECT_EQ(clipWindow(clip, 0, 6).values, clip.values);
    EXPECT_EQ(clipWindow(clip, 6, 0).frames, 0);
    EXPECT_THROW(clipWindow(clip, 4, 3), std::out_of_range);
    EXPECT_THROW(clipWindow(clip, -1, 2), std::out_of_range);
    EXPECT_THROW(clipWindow(clip, 0, -1), std::out_of_range);
}
