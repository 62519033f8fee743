#pragma once
// What foot-contact cleanup holds, shared by the export's foot lock (rotations of a character,
// foot_lock) and generation's foot pinning (HumanML3D features, foot_pinning): where and how
// strongly a foot is held at each frame, and the two-bone IK that puts a leg's end there.
#include <glm/glm.hpp>

#include <vector>

namespace come {

struct FootHold {
    std::vector<float> weight;     // per frame, 0 (free) .. 1 (held), smoothstep blends
    std::vector<glm::vec3> point;  // per frame where weight > 0: where the foot is held
};

// Where a contact run is held.
enum class HoldPoint {
    // Where the run starts; the hold point is dragged along only once the foot gets further
    // than the leash from it (the export's foot lock: a planted foot stays where it landed).
    kLanding,
    // The run's mean position, the hold never further than the leash from the foot (the foot
    // slides by the excess): the smallest corrections, split between the run's two ends, for
    // a foot that drifts over its whole contact (generation's pinning).
    kCentre,
};

// Contact runs of `planted` at least `minContactFrames` long hold `positions` at `point`, so
// that long or drifting contacts neither pop nor over-stretch the leg, blended in before and
// out after the run over `blendFrames` frames.
FootHold footHold(const std::vector<glm::vec3>& positions, const std::vector<bool>& planted,
                  float leash, int blendFrames, int minContactFrames,
                  HoldPoint point = HoldPoint::kLanding);

struct TwoBoneSolution {
    glm::vec3 knee, ankle;  // the new middle and end joints
    bool solved = false;    // false: a degenerate leg, left as it was
};

// Two-bone IK: hip H, knee K, ankle A (the lengths |HK| and |KA| kept) reaching for `target`;
// the knee stays in the plane of hip, target and the current knee, and a target out of reach is
// met as closely as the straightened (or folded) leg allows.
TwoBoneSolution solveTwoBone(const glm::vec3& hip, const glm::vec3& knee, const glm::vec3& ankle,
                             const glm::vec3& target);

}  // namespace come
