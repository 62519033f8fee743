// BvhClip accessors and the consistency check shared by the writer and forward kinematics.
#include <cmath>
#include <stdexcept>
#include <string>
#include <unordered_set>

#include "come/skeleton/bvh.hpp"

namespace come {

std::string_view bvhChannelName(BvhChannel channel) {
    switch (channel) {
        case BvhChannel::Xposition:
            return "Xposition";
        case BvhChannel::Yposition:
            return "Yposition";
        case BvhChannel::Zposition:
            return "Zposition";
        case BvhChannel::Xrotation:
            return "Xrotation";
        case BvhChannel::Yrotation:
            return "Yrotation";
        case BvhChannel::Zrotation:
            return "Zrotation";
    }
    return "?";
}

int BvhClip::channelCount() const {
    std::size_t n = 0;
    for (const auto& j : joints) n += j.channels.size();
    return static_cast<int>(n);
}

std::vector<int> BvhClip::channelStarts() const {
    std::vector<int> starts(joints.size() + 1, 0);
    for (std::size_t j = 0; j < joints.size(); ++j)
        starts[j + 1] = starts[j] + static_cast<int>(joints[j].channels.size());
    return starts;
}

const float* BvhClip::frame(int f) const {
    const std::size_t c = static_cast<std::size_t>(channelCount());
    if (f < 0 || f >= frames || motion.size() < (static_cast<std::size_t>(f) + 1) * c)
        throw std::out_of_range("BVH frame " + std::to_string(f) + " out of range (clip has " +
                                std::to_string(frames) + " frames)");
    return motion.data() + static_cast<std::size_t>(f) * c;
}

float* BvhClip::frame(int f) {
    return const_cast<float*>(static_cast<const BvhClip*>(this)->frame(f));
}

int BvhClip::findJoint(std::string_view name) const {
    for (std::size_t j = 0; j < joints.size(); ++j)
        if (joints[j].name == name) return static_cast<int>(j);
    return -1;
}

namespace {

bool finite3(const glm::vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// A name a BVH reader splits on nothing: no whitespace, control characters or braces.
bool writableName(const std::string& name) {
    if (name.empty()) return false;
    for (unsigned char c : name)
        if (c <= 0x20 || c == 0x7f || c == '{' || c == '}') return false;
    return true;
}

}  // namespace

void validateBvh(const BvhClip& clip, const std::string& what) {
    auto fail = [&](const std::string& msg) { throw std::runtime_error(what + ": " + msg); };
    if (clip.joints.empty()) fail("no joints");
    if (clip.frames < 0) fail("negative frame count");
    if (!(std::isfinite(clip.frameTime) && clip.frameTime > 0.0))
        fail("frame time must be a positive number of seconds");
    // Joints must be a depth-first listing: each joint's parent is on the path from the latest
    // root to the previous joint (what nested braces can express without reordering channels).
    std::vector<int> open;
    std::unordered_set<std::string> names;
    for (std::size_t j = 0; j < clip.joints.size(); ++j) {
        const auto& joint = clip.joints[j];
        const std::string label = "joint " + std::to_string(j) + " '" + joint.name + "'";
        if (!writableName(joint.name))
            fail(label + ": name must be non-empty, without spaces, control characters or braces");
        if (!names.insert(joint.name).second) fail(label + ": duplicate joint name");
        if (joint.parent < -1 || joint.parent >= static_cast<int>(j))
            fail(label + ": parent index " + std::to_string(joint.parent) +
                 " must name an earlier joint or be -1");
        while (!open.empty() && open.back() != joint.parent) open.pop_back();
        if (joint.parent >= 0 && open.empty())
            fail(label + ": not in depth-first order (its parent's block is already closed)");
        open.push_back(static_cast<int>(j));
        if (!finite3(joint.offset) || !finite3(joint.endSiteOffset))
            fail(label + ": offset is not finite");
        if (joint.channels.size() > 6) fail(label + ": more than 6 channels");
        unsigned seen = 0;
        for (BvhChannel c : joint.channels) {
            const unsigned bit = 1u << static_cast<unsigned>(c);
            if (static_cast<unsigned>(c) > 5 || (seen & bit))
                fail(label + ": invalid or repeated channel");
            seen |= bit;
        }
    }
    const auto expected =
        static_cast<unsigned long long>(clip.frames) * static_cast<unsigned>(clip.channelCount());
    if (clip.motion.size() != expected)
        fail("motion holds " + std::to_string(clip.motion.size()) + " values, expected frames (" +
             std::to_string(clip.frames) + ") x channels (" + std::to_string(clip.channelCount()) +
             ")");
    const std::size_t perFrame = static_cast<std::size_t>(clip.channelCount());
    for (std::size_t i = 0; i < clip.motion.size(); ++i)
        if (!std::isfinite(clip.motion[i]))
            fail("motion value " + std::to_string(i % perFrame) + " of frame " +
                 std::to_string(i / perFrame) + " is not finite");
}

std::vector<std::string> bvhPortabilityIssues(const BvhClip& clip) {
    std::vector<std::string> issues;
    int roots = 0;
    for (const auto& joint : clip.joints) roots += joint.parent < 0;
    if (roots > 1)
        issues.push_back(std::to_string(roots) + " roots: Assimp reads only files with one ROOT");
    for (const auto& joint : clip.joints) {
        int rotations = 0;
        for (BvhChannel c : joint.channels) rotations += isBvhRotation(c);
        if (rotations == 1 || rotations == 2)
            issues.push_back("joint '" + joint.name + "' has " + std::to_string(rotations) +
                             " rotation channels: Blender needs 0 or 3");
    }
    return issues;
}

}  // namespace come
