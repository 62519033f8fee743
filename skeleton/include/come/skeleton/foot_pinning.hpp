#pragma once
// Foot pinning in HumanML3D features, for generated clips: while a foot-contact channel (columns
// 259..262) says a foot is planted, that joint (ankle or toe) is held over the ground at the
// contact's centre, the other end of the foot goes with it, and the knee is re-solved by
// two-bone IK from the hip, blended in and out (foot_hold). Only the ground position (x, z) of the
// held joints moves: heights, the root, the upper body and the contacts stay the motion's own. The
// knee, ankle and toe joints' positions and velocities are rewritten; their rotation columns
// stay as decoded (nothing downstream rebuilds the legs from them: export solves rotations from
// positions). The export's foot lock (foot_lock) does the same on a character's rotations.
#include "come/skeleton/features.hpp"

namespace come {

struct FootPinOptions {
    float contactThreshold = 0.5f;  // a joint is planted when its channel exceeds it
    // ... and it moves less than this over the ground to and from its neighbours (m per
    // frame; HumanML3D labels a contact below about 4.5 cm per frame, but a walk guided onto a
    // path it did not take drags its planted feet faster: 5 cm held too few of them).
    float maxPlantedSpeed = 0.10f;
    int blendFrames = 4;
    int minContactFrames = 2;
    // A held joint is never moved further than this fraction of the leg's length: a generated
    // foot that drifts by up to about 25 cm over a contact is held, one that wanders further
    // slides by the excess (0.15 let dragged walks slide).
    float leashFraction = 0.30f;
};

struct FootPinReport {
    int pinnedFrames[2] = {0, 0};  // frames with a non-zero hold, left and right
    float maxCorrection = 0.0f;    // largest ground displacement of a held joint (m)
};

// The pinned copy of `clip` (20 fps features, real units).
FeatureClip pinPlantedFeet(const FeatureClip& clip, const FootPinOptions& options = {},
                           FootPinReport* report = nullptr);

// Rewrites joints `joints`' rotation-invariant positions and local velocities of `clip` from
// world positions `world` (what jointsFromFeatures gives), keeping the root: the inverse of
// jointsFromFeatures for those joints. The last frame's velocity (to a frame the clip does not
// have) is kept.
void setJointPositions(FeatureClip& clip, const JointClip& world, const std::vector<int>& joints);

}  // namespace come
