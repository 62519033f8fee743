// BVH writer: the plain layout Blender, Assimp and MotionBuilder read ("Frames: N",
// "Frame Time: T" with a space after each colon, one frame per line, LF endings).
#include <charconv>
#include <string>
#include <system_error>

#include "come/skeleton/atomic_file.hpp"
#include "come/skeleton/bvh.hpp"

namespace come {

namespace {

// Shortest text that reads back to exactly the same float/double ("0.0333333", "1e-05").
template <typename T>
void appendNumber(std::string& out, T value) {
    char buffer[32];
    if (value == 0) value = 0;  // write "-0" as "0"
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
    out.append(buffer, result.ptr);
}

void appendIndent(std::string& out, std::size_t depth) {
    out.append(2 * depth, ' ');
}

void appendVec3(std::string& out, const glm::vec3& v) {
    for (int i = 0; i < 3; ++i) {
        out += ' ';
        appendNumber(out, v[i]);
    }
}

}  // namespace

std::string formatBvh(const BvhClip& clip) {
    validateBvh(clip);
    std::string out;
    out.reserve(clip.joints.size() * 160 + clip.motion.size() * 10 + 64);
    out += "HIERARCHY\n";
    std::vector<int> open;  // joints whose block is open
    auto close = [&]() {
        const BvhJoint& joint = clip.joints[open.back()];
        if (joint.hasEndSite) {
            appendIndent(out, open.size());
            out += "End Site\n";
            appendIndent(out, open.size());
            out += "{\n";
            appendIndent(out, open.size() + 1);
            out += "OFFSET";
            appendVec3(out, joint.endSiteOffset);
            out += '\n';
            appendIndent(out, open.size());
            out += "}\n";
        }
        open.pop_back();
        appendIndent(out, open.size());
        out += "}\n";
    };
    for (std::size_t j = 0; j < clip.joints.size(); ++j) {
        const BvhJoint& joint = clip.joints[j];
        while (!open.empty() && open.back() != joint.parent) close();
        appendIndent(out, open.size());
        out += joint.parent < 0 ? "ROOT " : "JOINT ";
        out += joint.name;
        out += '\n';
        appendIndent(out, open.size());
        out += "{\n";
        appendIndent(out, open.size() + 1);
        out += "OFFSET";
        appendVec3(out, joint.offset);
        out += '\n';
        // Every reader accepts "CHANNELS 0"; Assimp and Blender require the line itself.
        appendIndent(out, open.size() + 1);
        out += "CHANNELS ";
        out += std::to_string(joint.channels.size());
        for (BvhChannel c : joint.channels) {
            out += ' ';
            out += bvhChannelName(c);
        }
        out += '\n';
        open.push_back(static_cast<int>(j));
    }
    while (!open.empty()) close();
    out += "MOTION\nFrames: ";
    out += std::to_string(clip.frames);
    out += "\nFrame Time: ";
    appendNumber(out, clip.frameTime);
    out += '\n';
    const std::size_t channels = static_cast<std::size_t>(clip.channelCount());
    for (int f = 0; f < clip.frames && channels > 0; ++f) {
        const float* values = clip.frame(f);
        for (std::size_t c = 0; c < channels; ++c) {
            if (c) out += ' ';
            appendNumber(out, values[c]);
        }
        out += '\n';
    }
    return out;
}

void writeBvh(const std::filesystem::path& path, const BvhClip& clip) {
    std::string text;
    try {
        text = formatBvh(clip);
    } catch (const std::exception& e) {
        throw std::runtime_error(path.string() + ": cannot write BVH: " + e.what());
    }
    writeFileAtomically(path, text);
}

}  // namespace come
