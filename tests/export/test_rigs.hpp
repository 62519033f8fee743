#pragma once
// Test characters built from the mannequin's geometry but with other rigs' conventions: Mixamo
// names under an "Armature" with a 0.01 scale (centimetre bones, local Y along each bone, extra
// finger and end bones), and the Bandai names (joint_Root, two spine bones, local X along each
// bone, centimetres).
#include "come/skeleton/animation.hpp"
#include "come/skeleton/character.hpp"
#include "come/skeleton/humanml3d.hpp"
#include "come/skeleton/joint_map.hpp"

namespace come::test {

Skeleton mixamoNamedSkeleton();
Skeleton bandaiNamedSkeleton();
// Rotates every frame of a clip about +Y through the origin by `degrees`.
JointClip rotateClip(const JointClip& clip, float degrees);
// Largest angle (degrees) between consecutive frames' local rotations of any bone.
float maxFrameToFrameDegrees(const Animation& animation, int* bone = nullptr, int* frame = nullptr);
// Largest frame-to-frame change of any mapped bone's twist about its own direction (degrees): the
// part of a bone's global rotation change that moving its child does not explain. A flipped
// bone shows as a jump towards 180.
float maxTwistJumpDegrees(const Skeleton& skeleton, const JointMap& map, const Animation& animation,
                          int* joint = nullptr, int* frame = nullptr);

}  // namespace come::test
