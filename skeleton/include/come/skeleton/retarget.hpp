#pragma once
// Retargeting HumanML3D motion (22 global joint positions per frame) onto a character's
// skeleton: per-bone local rotations that make the character's mapped bones follow the clip.
//
// How it solves, per frame and down the hierarchy:
// - the pelvis and the chest (joints with a centre child and a left/right pair) get the full
//   rotation from two directions (centre child, left-right axis), which positions determine;
// - every other mapped bone is swung, relative to its parent's current frame, from its rest
//   direction to the clip's direction towards its child; the twist about the bone is then the
//   smallest one relative to the parent (the rest pose's twist), which is continuous over time
//   and singular only for anatomically impossible poses (a limb folded back onto itself), so
//   facing backwards or bending far cannot flip it. Optionally the twist is taken from the
//   clip's 6D rotations instead (TwistSource::kClipRotations), rate-limited so that the
//   reference's own singularities cannot flip a bone;
// - rest poses can be T-, A- or any pose: only rest directions are used;
// - when a bone's length matches the clip's (scaled), it aims at the child's target position
//   from where the chain actually is, so small proportion differences do not accumulate;
// - root motion is scaled by the leg-length ratio, or removed (in place) and kept as a track.
#include <array>
#include <vector>

#include <glm/gtc/quaternion.hpp>

#include "come/skeleton/animation.hpp"
#include "come/skeleton/character.hpp"
#include "come/skeleton/humanml3d.hpp"
#include "come/skeleton/joint_map.hpp"

namespace come {

enum class TwistSource {
    kMinimal,        // minimal twist relative to the parent (positions only)
    kClipRotations,  // twist of the clip's 6D rotations (needs RetargetInput::rotations)
};

struct RetargetOptions {
    bool inPlace = false;  // remove the root's ground-plane motion into Animation::rootTrack
    TwistSource twist = TwistSource::kMinimal;
    // kClipRotations: the fastest twist change per second the solver follows.
    float maxTwistDegreesPerSecond = 360.0f;
    // Bones whose length differs from the clip's (scaled) by less than this fraction aim at the
    // child's position; others copy the clip's direction.
    float aimTolerance = 0.15f;
};

struct RetargetInput {
    JointClip joints;  // metres, Y up, HumanML3D joint order
    float fps = kFps;
    // Optional: per frame, HumanML3D's rotations as localRotationsFromFeatures returns them
    // ([0] root yaw, [j] the rotation applied to the bone from j's parent chain to j).
    std::vector<std::array<glm::quat, kNumJoints>> rotations;
};

struct RetargetResult {
    Animation animation;
    float scale = 1.0f;  // character units per clip metre (leg-length ratio x unit ratio)
};

// Leg length (hip -> knee -> ankle, both sides averaged) of the character's rest pose over the
// clip's (the mean over its frames); throws when either is degenerate.
float legLengthScale(const Skeleton& skeleton, const JointMap& map, const JointClip& joints);
// Hip to ankle, the mean of both legs: of the mapped bones at rest, and of a clip's frames.
float restLegLength(const Skeleton& skeleton, const JointMap& map);
double meanLegLength(const JointClip& joints);

// Throws std::runtime_error for an invalid map, an empty or non-finite clip, or mismatched
// rotation counts.
RetargetResult retarget(const Skeleton& skeleton, const JointMap& map, const RetargetInput& input,
                        const RetargetOptions& options = {});

// Positions of the 22 joints on the character (the mapped bones' global positions; unmapped
// optional joints get their nearest mapped ancestor's position), divided by `scale`: for round
// trips against the source clip. An in-place animation gets its root track added back.
JointClip characterJointPositions(const Skeleton& skeleton, const JointMap& map,
                                  const Animation& animation, float scale);

// Shortest rotation taking unit vector a to unit vector b; for opposite vectors a half turn
// about an axis perpendicular to a.
glm::quat rotationBetween(const glm::vec3& a, const glm::vec3& b);

}  // namespace come
