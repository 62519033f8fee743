// Frame-rate conversion: counts, exact values at shared instants, slerp between.
#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "come/skeleton/mannequin.hpp"
#include "come/skeleton/resample.hpp"

namespace come {
namespace {

Animation turning(int frames) {
    const Skeleton s = smplSkeleton();
    Animation a = restAnimation(s, frames, 20.0f);
    for (int f = 0; f < frames; ++f) {
        // Bone 1 turns 9 degrees per frame about Y; the root walks 0.05 per frame along Z.
        a.rotation(f, 1) = glm::angleAxis(glm::radians(9.0f * f), glm::vec3(0, 1, 0));
        a.translation(f, 0) = glm::vec3(0, 0.9f, 0.05f * f);
    }
    return a;
}

TEST(Resample, FrameCounts) {
    EXPECT_EQ(resampledFrameCount(170, 20, 20), 170);
    EXPECT_EQ(resampledFrameCount(170, 20, 30), 254);
    EXPECT_EQ(resampledFrameCount(170, 20, 60), 508);
    EXPECT_EQ(resampledFrameCount(1, 20, 60), 1);
    EXPECT_EQ(resampledFrameCount(41, 20, 30), 61);
    EXPECT_THROW(resampledFrameCount(0, 20, 30), std::runtime_error);
    EXPECT_THROW(resampledFrameCount(10, 20, 0), std::runtime_error);
    EXPECT_THROW(resampledFrameCount(10, 20, NAN), std::runtime_error);
}

TEST(Resample, ValuesAt30And60) {
    const Animation a = turning(41);
    for (float fps : {30.0f, 60.0f}) {
        const Animation r = resampleAnimation(a, fps);
        EXPECT_EQ(r.fps, fps);
        EXPECT_EQ(r.frames, resampledFrameCount(41, 20, fps));
        for (int i = 0; i < r.frames; ++i) {
            const float t = i / fps;  // seconds
            const float angle = glm::radians(9.0f * 20.0f * t);
            const glm::quat expected = glm::angleAxis(angle, glm::vec3(0, 1, 0));
            EXPECT_GT(std::fabs(glm::dot(expected, r.rotation(i, 1))), 1.0f - 1e-6f)
                << "frame " << i;
            EXPECT_NEAR(r.translation(i, 0).z, 0.05f * 20.0f * t, 1e-5f);
            EXPECT_NEAR(r.translation(i, 0).y, 0.9f, 1e-6f);
        }
        // Frames at instants the source has are copied exactly.
        const int every = static_cast<int>(fps / 10.0f);  // 20 fps frame 2k == fps frame k*every
        for (int k = 0; 2 * k < a.frames && k * every < r.frames; ++k)
            EXPECT_NEAR(glm::dot(r.rotation(k * every, 1), a.rotation(2 * k, 1)), 1.0f, 1e-6f);
    }
}

TEST(Resample, ShortestPathAndRootTrack) {
    Animation a = turning(3);
    a.rotation(1, 1) = -a.rotation(1, 1);  // same rotation, other sign
    a.rootTrack = {glm::vec3(0), glm::vec3(1, 0, 0), glm::vec3(2, 0, 0)};
    const Animation r = resampleAnimation(a, 60.0f);
    ASSERT_EQ(r.frames, 7);
    ASSERT_EQ(r.rootTrack.size(), 7u);
    EXPECT_NEAR(r.rootTrack[1].x, 1.0f / 3.0f, 1e-6f);
    for (int i = 1; i < r.frames; ++i)
        EXPECT_GT(glm::dot(r.rotation(i, 1), r.rotation(i - 1, 1)), 0.99f) << "frame " << i;
}

}  // namespace
}  // namespace come
