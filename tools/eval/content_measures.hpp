#pragma once
// What a clip's joints do, measured once per clip for the content checks (content_checks.hpp):
// pelvis travel, heading change, flight, where the wrists and feet go. Input: HumanML3D joints
// (20 fps, metres, Y up), real or generated. Directions are taken in the clip's own starting
// frame (the facing of its first half second), so a clip that starts anywhere, facing anywhere,
// measures the same; heights are taken from the clip's own floor (generated clips may float).
#include <array>
#include <string>
#include <vector>

#include "come/skeleton/humanml3d.hpp"

namespace come::eval {

struct ContentMeasures {
    float seconds = 0;  // clip length

    // Pelvis over the ground, in metres along the starting facing (forward) and its left.
    float forward = 0;       // net displacement forward (negative: backwards)
    float lateral = 0;       // net displacement to the left (negative: right)
    float path = 0;          // horizontal path length, sampled every quarter second
    float speed = 0;         // path / seconds, m/s
    float straightness = 0;  // net displacement / path (1: a straight line; 0: back where it began)
    float turnDegrees = 0;   // heading change from the first to the last half second, + = left

    float flight = 0;  // fraction of frames with both feet more than 5 cm off the floor

    // Fractions of frames with that wrist (both: each of them) above the head joint.
    float aboveHeadRight = 0, aboveHeadLeft = 0, aboveHeadBoth = 0;
    // Side-to-side wrist swings of at least 8 cm (in the body's frame, relative to the neck)
    // counted while the wrist is above its elbow and the chest: a wave swings, a raise goes up
    // and down. (Not "above the shoulder": feminine and elderly takes wave at shoulder height.)
    int swingsRight = 0, swingsLeft = 0;
    // Fraction of frames with the right / left wrist held out at least 40 cm from its shoulder
    // over the ground, between hip and head height (showing the way).
    float reachRight = 0, reachLeft = 0;
    // Fast forward wrist extensions: the wrist passes 30 cm in front of the chest at chest to
    // head height, moving forward at >= 1.5 m/s, the other hand not on the same grip.
    int punches = 0;
    // Highest ankle height above the floor (m) over frames where that ankle is at least 20 cm
    // in front of the pelvis and the other foot is near the floor: a kick's foot.
    float kickHeight = 0;
    // Fast two-handed down-swings: both wrists above the head and within 20 cm of each other
    // (one grip), then their mean height falls by at least 50 cm within half a second.
    int slashes = 0;
    // Largest forward lean of the head over the pelvis from vertical, degrees, held for at least
    // a quarter second: with both wrists below the chest (a bow bends forward, arms down) and
    // with both above it (a call leans forward with the hands at the mouth); -90 when never.
    float leanArmsDown = 0, leanArmsUp = 0;
    // Mean speed (m/s) of the wrists and of the ankles relative to the pelvis: how much the limbs
    // move apart from the body's travel.
    float wristActivity = 0, ankleActivity = 0;
};

// Measures a clip of at least 2 frames with finite positions; throws std::invalid_argument
// otherwise.
ContentMeasures measureContent(const JointClip& clip);

// The measures as (name, value) pairs in a fixed order (for tables and calibration dumps).
std::vector<std::pair<std::string, float>> measureColumns(const ContentMeasures& m);

}  // namespace come::eval
