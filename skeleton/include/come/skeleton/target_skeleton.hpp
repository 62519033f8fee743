#pragma once
// HumanML3D's target skeleton: the joint offsets its "uniform skeleton" step retargets every
// motion to (the raw offset directions scaled by one reference frame's bone lengths).
#include "come/skeleton/humanml3d.hpp"

namespace come {

// Embedded constants equal to humanml3d-reference/target_offsets.npy (metres).
const SkeletonOffsets& humanml3dTargetOffsets();
// Its legs' length, hip to ankle, the mean of both sides (metres).
float humanml3dTargetLegLength();

// Offsets of a skeleton with the raw directions (kRawOffsets) and the bone lengths measured on
// frame `frame` of `clip` (HumanML3D's Skeleton.get_offsets_joints).
SkeletonOffsets offsetsFromJoints(const JointClip& clip, int frame = 0);

}  // namespace come
