#pragma once
// A motion file written by an exporter (this project's or another tool's) read back as HumanML3D
// joints, to preview it: a BVH of any rig, or the first animation of a glTF/GLB, FBX or COLLADA
// file. The skeleton is mapped as a character's is (automatically, or by a joint map JSON); units
// come from the legs' length and the up axis from the first frame (Z-up files stand up again).
#include <string>

#include "come/skeleton/humanml3d.hpp"

namespace come {

// .bvh, .glb, .gltf, .fbx or .dae (case-insensitive).
bool isMotionFilePath(const std::string& path);

// "+Y", "-Y", "+Z", "-Z", "+X" or "-X": what readMotionFileJoints' `upAxis` accepts.
bool isUpAxisName(const std::string& name);

struct MotionFileJoints {
    JointClip joints;         // 20 fps, HumanML3D order, legs scaled to HumanML3D's length; joints
                              // the map leaves out are placed where HumanML3D's skeleton has them
    float sourceFps = 0.0f;   // a BVH's frame rate; 20 for keyed formats (sampled at 20 fps)
    int sourceFrames = 0;     // frames read (as sampled)
    float metresPerUnit = 1;  // the scale applied to the file's units
    std::string upAxis;       // the file's up axis ("+Y", "+Z", ...: the first frame's pelvis to
                              // head), turned to +Y
};

// Throws std::runtime_error naming the file: unreadable, no animation, a rig that cannot be
// mapped, or longer than an hour. `upAxis` ("+Y", "-Y", "+Z", "-Z", "+X", "-X") overrides the
// detection, for takes whose first frame does not stand (a take that starts lying down);
// anything else is an error. Units need no override: every take's legs are scaled to
// HumanML3D's length (as HumanML3D retargets every subject onto one skeleton), so the file's
// unit changes nothing but `metresPerUnit`.
MotionFileJoints readMotionFileJoints(const std::string& path, const std::string& jointMapPath = {},
                                      const std::string& upAxis = {});

// The file as a HumanML3D clip: its joints processed as HumanML3D does (featuresFromJoints: on
// the floor, starting at the origin facing +Z; one frame fewer), and the joints those features
// give. What `come export --in`, the C ABI's come_clip_load and the importers read.
struct MotionFileClip {
    FeatureClip features;
    JointClip joints;
};
MotionFileClip readMotionFileClip(const std::string& path, const std::string& jointMapPath = {});

}  // namespace come
