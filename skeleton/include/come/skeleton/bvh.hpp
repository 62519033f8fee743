#pragma once
// BVH (Biovision Hierarchy) motion files: parsing real-world files, writing files that Blender
// and Assimp import, and forward kinematics with the BVH rotation convention.
//
// Conventions (what every function here assumes):
// - Joints are stored in depth-first file order: a parent always comes before its children. A file
//   may hold several roots (several ROOT blocks); each has parent -1.
// - Rotation channels are Euler angles in degrees, applied intrinsically in the order the CHANNELS
//   line lists them: for "Zrotation Xrotation Yrotation" the local rotation is Rz * Rx * Ry acting
//   on column vectors (the first listed axis is the outermost).
// - Position channels replace the joint's OFFSET on the axes they name (the standard behaviour of
//   Blender, Assimp and MotionBuilder): a joint with Xposition Yposition Zposition is translated by
//   the channel values, not by OFFSET + values. Axes without a position channel keep the OFFSET.
// - Local transform of a joint = translate(translation) * rotate(local rotation); the global
//   transform is parent global * local. Positions are in the file's units.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

namespace come {

enum class BvhChannel : std::uint8_t {
    Xposition,
    Yposition,
    Zposition,
    Xrotation,
    Yrotation,
    Zrotation
};

// "Xposition", ... exactly as BVH spells them.
std::string_view bvhChannelName(BvhChannel channel);
inline bool isBvhPosition(BvhChannel c) {
    return c <= BvhChannel::Zposition;
}
inline bool isBvhRotation(BvhChannel c) {
    return c >= BvhChannel::Xrotation;
}
// 0, 1, 2 for the X, Y, Z axis of the channel.
inline int bvhChannelAxis(BvhChannel c) {
    return static_cast<int>(c) % 3;
}

struct BvhJoint {
    std::string name;
    int parent = -1;  // index into BvhClip::joints, -1 for a root
    glm::vec3 offset{0.0f};
    std::vector<BvhChannel> channels;  // file order
    bool hasEndSite = false;
    glm::vec3 endSiteOffset{0.0f};
};

struct BvhClip {
    std::vector<BvhJoint> joints;  // depth-first file order; parents before children
    int frames = 0;
    double frameTime = 0.0;     // seconds per frame
    std::vector<float> motion;  // frames x channelCount(), channels in file (joint) order

    // Sum of all joints' channel counts: the number of values in one frame.
    int channelCount() const;
    // Index of joint j's first channel inside a frame (channelStarts()[j]); size joints.size()+1.
    std::vector<int> channelStarts() const;
    // Pointer to frame f's channelCount() values; f must be in [0, frames).
    const float* frame(int f) const;
    float* frame(int f);
    // Joint index by exact name, -1 when absent.
    int findJoint(std::string_view name) const;
};

// Upper bounds that keep a hostile file from exhausting memory or the stack.
struct BvhLimits {
    int maxJoints = 4096;
    int maxDepth = 256;
    int maxChannelsPerJoint = 6;
    // 9.7 hours at 30 fps. Also bounds what a reader builds from a clip whose frames cost almost
    // no bytes (one channel: 2 bytes a frame): its 22-joint clip is at most 277 MB.
    int maxFrames = 1 << 20;
    std::int64_t maxValues = std::int64_t{1} << 31;   // frames x channelCount
    std::size_t maxFileBytes = std::size_t{1} << 30;  // readBvh only (1 GiB)
    // A motion without channels has no values backing its frame count, yet readers of the clip
    // spend memory per frame (a joint clip is 264 bytes a frame): 36 minutes at 30 fps.
    int maxFramesWithoutChannels = 1 << 16;
};

// Parses BVH text. `nameForErrors` prefixes every error: errors are std::runtime_error with the
// message "name:line: what went wrong". Accepts LF or CRLF line endings, tabs, any channel order,
// 0..6 channels per joint (each channel at most once), End Site blocks, several ROOT blocks,
// scientific notation, "Frame Time:" written with any spacing/case ("Frame Time:", "FrameTime:",
// "Frame Time =" ...). The number of motion values must match exactly Frames x channelCount;
// values must be finite. Never crashes on any input.
BvhClip parseBvh(std::string_view text, const std::string& nameForErrors,
                 const BvhLimits& limits = {});
// Reads and parses a file (bounded by limits.maxFileBytes); errors name the path.
BvhClip readBvh(const std::filesystem::path& path, const BvhLimits& limits = {});

// Checks that a clip is internally consistent and writable (parents before children, names
// non-empty without whitespace or braces, unique names, channels at most once per joint,
// motion size = frames x channelCount, finite numbers, frameTime > 0). Throws std::runtime_error
// naming `what` and the offending joint or frame.
void validateBvh(const BvhClip& clip, const std::string& what = "BVH clip");

// Why other tools may refuse or misread a valid clip, one line per issue (empty when portable):
// several roots (Assimp 5.2 stops at the second ROOT) and joints with 1 or 2 rotation channels
// (Blender 3.4's importer fails on them). Writers that target other tools should check this.
std::vector<std::string> bvhPortabilityIssues(const BvhClip& clip);

// Standard layout (two-space indent, "CHANNELS n ...", "End Site", "Frames:", "Frame Time:"),
// LF line endings, each number in the shortest form that reads back to the same float (the
// write-read round trip is bit-exact). Validates first (validateBvh).
std::string formatBvh(const BvhClip& clip);
// formatBvh written through writeFileAtomically: no partial file on failure.
void writeBvh(const std::filesystem::path& path, const BvhClip& clip);

// Forward kinematics for one frame (frame in [0, frames); a clip with frames == 0 may be passed
// frame 0 only when it has no channels, which gives the rest pose).
// Local rotation of each joint (identity for joints without rotation channels).
std::vector<glm::quat> bvhLocalRotations(const BvhClip& clip, int frame);
// Local translation of each joint: OFFSET, with axes that have position channels replaced.
std::vector<glm::vec3> bvhLocalTranslations(const BvhClip& clip, int frame);
// Global rotation and position of each joint.
void bvhGlobalTransforms(const BvhClip& clip, int frame, std::vector<glm::quat>& rotations,
                         std::vector<glm::vec3>& positions);
// Global position of each joint, file units.
std::vector<glm::vec3> bvhGlobalPositions(const BvhClip& clip, int frame);
// Global position of each joint's End Site (the joint's own position when it has none).
std::vector<glm::vec3> bvhEndSitePositions(const BvhClip& clip, int frame);

// Euler angles (degrees) whose composition in the given rotation-channel order is `q`: the
// inverse of what bvhLocalRotations does, for writers. `order` holds three distinct rotation
// channels; component i of the result is the angle about order[i]'s axis. The middle angle lies in
// [-90, 90]; the others in [-180, 180].
glm::vec3 bvhEulerFromQuat(const glm::quat& q, const BvhChannel order[3]);
// Rotation for Euler angles (degrees) `angles[i]` about the axis of `order[i]`, composed in order.
glm::quat bvhQuatFromEuler(const float angles[3], const BvhChannel order[3]);

}  // namespace come
