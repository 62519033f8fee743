#pragma once
// A contact sheet of a motion: a few evenly spaced frames drawn as stick figures from the side,
// the front and above, so that a person (or a test) can see what a clip does without a viewer.
//
// Views (HumanML3D convention: Y up, the body faces +Z at the start, its left side is +X):
// - side: seen from the body's right (-X), forward (+Z) to the screen's right; the camera follows
//   the root horizontally, ground ticks every 0.5 m are fixed in the world, so travel shows as
//   ticks sliding left;
// - front: seen from +Z looking back, so the body's left (+X) is on the screen's right, like a
//   person facing you; the camera follows the root;
// - top: seen from above with +Z up the screen (so +X, the body's left, is on the screen's left):
//   the whole root path in grey, the pose of the frame, and its facing as an arrow.
// Left limbs are blue, right limbs red, the spine black.
#include <string>
#include <vector>

#include "come/skeleton/humanml3d.hpp"
#include "come/skeleton/image.hpp"

namespace come {

struct ContactSheetOptions {
    int frames = 8;         // columns, 1..64 (fewer when the clip is shorter)
    std::string title;      // caption line at the top (truncated to fit)
    float fps = kFps;       // for the time labels
    int panelWidth = 170;   // pixels per column, 60..1024
    int panelHeight = 210;  // pixels per view row, 60..1024
    bool topView = true;
};

// `count` frame indices evenly spaced over [0, clipFrames - 1], first and last included, distinct.
std::vector<int> contactSheetFrames(int clipFrames, int count);

// Throws std::invalid_argument for an empty clip, non-finite positions or options out of range.
Image renderContactSheet(const JointClip& clip, const ContactSheetOptions& options = {});

// The body's facing direction on the ground (XZ, unit) at a frame, from the hips and shoulders
// across-vectors as HumanML3D computes it: cross(Y, across) with across = (r_hip - l_hip) +
// (r_shoulder - l_shoulder). Used by the top view and by tests of turning.
glm::vec3 facingDirection(const JointClip& clip, int frame);

}  // namespace come
