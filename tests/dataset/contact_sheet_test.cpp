// Contact sheets: the frame choice, and that the views put the body's left where documented.
#include "come/skeleton/contact_sheet.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "support/shared_dir.hpp"

namespace {

// A standing figure built from the raw offset directions (0.25 m bones), its left arm (+X)
// raised above the head and the whole body walking 1 m along +Z over the clip.
come::JointClip standingFigure(int frames) {
    come::JointClip clip(frames);
    for (int f = 0; f < frames; ++f) {
        for (int j = 0; j < come::kNumJoints; ++j) {
            const int parent = come::kJointParents[j];
            glm::vec3 dir = come::kRawOffsets[j];
            if (j == come::kLeftElbow || j == come::kLeftWrist) dir = {0, 1, 0};
            clip.at(f, j) = parent < 0 ? glm::vec3(0, 1.0f, f / float(frames))
                                       : clip.at(f, parent) + dir * 0.25f;
        }
    }
    return clip;
}

TEST(ContactSheet, FramesAreEvenlySpacedAndDistinct) {
    EXPECT_EQ(come::contactSheetFrames(100, 5), (std::vector<int>{0, 25, 50, 74, 99}));
    EXPECT_EQ(come::contactSheetFrames(3, 8), (std::vector<int>{0, 1, 2}));
    EXPECT_EQ(come::contactSheetFrames(1, 4), (std::vector<int>{0}));
    EXPECT_TRUE(come::contactSheetFrames(0, 4).empty());
}

TEST(ContactSheet, FrontViewShowsTheLeftArmOnTheScreenRight) {
    const come::JointClip clip = standingFigure(20);
    come::ContactSheetOptions options;
    options.frames = 2;
    options.title = "left arm up";
    const come::Image sheet = come::renderContactSheet(clip, options);
    EXPECT_EQ(sheet.width(), 56 + 2 * options.panelWidth);
    // Row 1 (front view) of column 0: blue ink right of the panel centre, none left of it.
    const int left = 56, top = 26 + options.panelHeight;
    const int cx = left + options.panelWidth / 2;
    int blueRight = 0, blueLeft = 0;
    for (int y = top + 2; y < top + options.panelHeight - 2; ++y)
        for (int x = left + 2; x < left + options.panelWidth - 2; ++x) {
            const come::Rgb p = sheet.pixel(x, y);
            if (p.b > 150 && p.r < 120) (x > cx ? blueRight : blueLeft)++;
        }
    EXPECT_GT(blueRight, 20);
    EXPECT_LT(blueLeft, blueRight / 10);
    come::savePng(sheet, come::test::scratchDir("sheet") / "sheet.png");
}

TEST(ContactSheet, FacingOfTheRawSkeletonIsPlusZ) {
    const come::JointClip clip = standingFigure(2);
    const glm::vec3 facing = come::facingDirection(clip, 0);
    EXPECT_NEAR(facing.z, 1.0f, 1e-5f);
}

TEST(ContactSheet, RejectsBadInput) {
    come::JointClip clip = standingFigure(4);
    come::ContactSheetOptions options;
    options.frames = 0;
    EXPECT_THROW(come::renderContactSheet(clip, options), std::invalid_argument);
    clip.at(1, 3).x = std::nanf("");
    EXPECT_THROW(come::renderContactSheet(clip), std::invalid_argument);
    EXPECT_THROW(come::renderContactSheet(come::JointClip{}), std::invalid_argument);
}

}  // namespace
