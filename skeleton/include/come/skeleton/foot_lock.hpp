#pragma once
// Foot-contact cleanup: while the clip's foot-contact channels (HumanML3D feature columns
// 259..262) say a foot is planted, its ankle is held where the contact began and the leg
// (hip -> knee -> ankle) is re-solved with two-bone IK in the knee's current bend plane; the
// hold blends in and out over a few frames so that feet never pop. The foot keeps its global
// orientation while held. Only the ankle channels lock (a toe-only contact is a heel lifting).
#include <array>
#include <vector>

#include "come/skeleton/animation.hpp"
#include "come/skeleton/character.hpp"
#include "come/skeleton/humanml3d.hpp"
#include "come/skeleton/joint_map.hpp"

namespace come {

struct FootLockOptions {
    float contactThreshold = 0.5f;  // a foot is planted when its ankle channel exceeds it
    int blendFrames = 3;            // frames to blend in before and out after a contact
    int minContactFrames = 2;       // shorter contacts are ignored as noise
    // The hold point follows the clip's ankle once it is further away than this fraction of the
    // leg length (HumanML3D marks contact below ~4.5 cm per frame, so "planted" feet drift).
    float leashFraction = 0.03f;
};

// Per frame: left ankle, left foot, right ankle, right foot (HumanML3D's order).
using FootContacts = std::vector<std::array<float, 4>>;
FootContacts footContactsFromFeatures(const FeatureClip& features);

struct FootLockReport {
    int lockedFrames[2] = {0, 0};  // frames with a non-zero hold, left and right
    float maxCorrection = 0.0f;    // largest ankle displacement applied, character units
};

// Modifies `animation` (whose frames correspond to the contact frames) in place.
FootLockReport applyFootLock(const Skeleton& skeleton, const JointMap& map, Animation& animation,
                             const FootContacts& contacts, const FootLockOptions& options = {});

}  // namespace come
