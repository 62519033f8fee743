#pragma once
// HumanML3D's mirror augmentation (the "M" clips): x -> -x with left and right swapped, in
// joints, features and captions.
#include <string>

#include "come/skeleton/humanml3d.hpp"

namespace come {

// x -> -x and each joint exchanged with its kMirrorJoint counterpart.
JointClip mirrorJoints(const JointClip& joints);
// The same mirror applied directly to the 263 features (negated yaw velocity and X components,
// 6D rotations conjugated by the reflection, left/right columns and foot contacts swapped).
FeatureClip mirrorFeatures(const FeatureClip& features);
// Swaps left/right words ("left" <-> "right", also inside "left-hand", "leftward"), keeping
// the case of each word, as HumanML3D does for its mirrored captions.
std::string mirrorCaption(const std::string& text);

}  // namespace come
