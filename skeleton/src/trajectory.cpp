#include "come/skeleton/trajectory.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "come/skeleton/atomic_file.hpp"
#include "come/skeleton/humanml3d.hpp"
#include "come/skeleton/json_fields.hpp"

namespace come {

namespace {

using json_fields::checkKeys;
using json_fields::fail;
using json_fields::finiteNumber;
using json_fields::secondsText;
using nlohmann::json;

// Root object, the keyframes/frames array, one keyframe or one [x, y, z]: nothing deeper.
constexpr int kMaxDepth = 3;

float coordinate(const json& value, const std::string& name, const std::string& field) {
    const double v = finiteNumber(value, name, field);
    if (std::fabs(v) > kMaxTrajectoryCoordinate)
        fail(name, field,
             "must be within +-" + std::to_string(int(kMaxTrajectoryCoordinate)) + " m");
    return static_cast<float>(v);
}

void parseKeyframes(const json& keys, TrajectoryConstraint& out, const std::string& name) {
    if (!keys.is_array()) fail(name, "keyframes", "must be an array of {t, x, y, z}");
    // Checked before the loop so that a huge array costs nothing more than its parse.
    if (keys.size() > size_t(out.frames))
        fail(name, "keyframes",
             std::to_string(keys.size()) + " keyframes for a clip of " +
                 std::to_string(out.frames) + " frames");
    double lastT = -1.0;
    int lastFrame = -1;
    for (size_t i = 0; i < keys.size(); ++i) {
        const std::string at = "keyframes[" + std::to_string(i) + "]";
        const json& k = keys[i];
        if (!k.is_object()) fail(name, at, "must be an object {t, x, y, z}");
        checkKeys(k, {"t", "x", "y", "z"}, name, at + ".");
        for (const char* required : {"t", "x", "y", "z"})
            if (!k.contains(required)) fail(name, at + "." + required, "missing");
        const double t = finiteNumber(k["t"], name, at + ".t");
        if (t < 0.0) fail(name, at + ".t", "must be >= 0");
        if (i > 0 && t <= lastT)
            fail(name, at + ".t",
                 "times must be strictly increasing (" + secondsText(t) + " after " +
                     secondsText(lastT) + ")");
        const int f = json_fields::frameAtSeconds(t, out.frames, name, at + ".t");
        if (f == lastFrame)
            fail(name, at + ".t",
                 secondsText(t) + " falls on frame " + std::to_string(f) +
                     " as the previous keyframe does");
        lastT = t;
        lastFrame = f;
        out.xyz[3 * size_t(f) + 0] = coordinate(k["x"], name, at + ".x");
        out.xyz[3 * size_t(f) + 1] = coordinate(k["y"], name, at + ".y");
        out.xyz[3 * size_t(f) + 2] = coordinate(k["z"], name, at + ".z");
        out.mask[size_t(f)] = 1;
    }
}

void parseFrames(const json& frames, TrajectoryConstraint& out, const std::string& name) {
    if (!frames.is_array()) fail(name, "frames", "must be an array of [x, y, z] or null");
    if (frames.size() > size_t(out.frames))
        fail(name, "frames",
             std::to_string(frames.size()) + " entries for a clip of " +
                 std::to_string(out.frames) + " frames");
    for (size_t f = 0; f < frames.size(); ++f) {
        const std::string at = "frames[" + std::to_string(f) + "]";
        const json& p = frames[f];
        if (p.is_null()) continue;
        if (!p.is_array() || p.size() != 3) fail(name, at, "must be [x, y, z] or null");
        for (size_t a = 0; a < 3; ++a)
            out.xyz[3 * f + a] = coordinate(p[a], name, at + "[" + std::to_string(a) + "]");
        out.mask[f] = 1;
    }
}

void validate(const TrajectoryConstraint& t, const std::string& what) {
    if (t.frames < 1 || t.frames > kMaxTrajectoryFrames)
        fail(what, "", "frames must be in [1, " + std::to_string(kMaxTrajectoryFrames) + "]");
    if (t.xyz.size() != 3 * size_t(t.frames) || t.mask.size() != size_t(t.frames))
        fail(what, "", "xyz must hold frames * 3 values and mask frames values");
    bool any = false;
    for (int f = 0; f < t.frames; ++f) {
        if (!t.mask[size_t(f)]) continue;
        any = true;
        for (int a = 0; a < 3; ++a) {
            const float v = t.xyz[3 * size_t(f) + size_t(a)];
            if (!std::isfinite(v) || std::fabs(v) > kMaxTrajectoryCoordinate)
                fail(what, "",
                     "frame " + std::to_string(f) + " is not finite or beyond +-" +
                         std::to_string(int(kMaxTrajectoryCoordinate)) + " m");
        }
    }
    if (!any) fail(what, "", "no constrained frame");
}

}  // namespace

TrajectoryConstraint parseTrajectory(std::string_view text, int frames, const std::string& name) {
    if (frames < 1 || frames > kMaxTrajectoryFrames)
        throw std::invalid_argument(name + ": clip length " + std::to_string(frames) +
                                    " frames is outside [1, " +
                                    std::to_string(kMaxTrajectoryFrames) + "]");
    if (text.size() > kMaxTrajectoryBytes)
        fail(name, "", "larger than " + std::to_string(kMaxTrajectoryBytes) + " bytes");
    const json root = json_fields::parseStrict(text, name, kMaxDepth);
    if (!root.is_object()) fail(name, "", "a trajectory must be a JSON object");
    checkKeys(root, {"fps", "keyframes", "frames"}, name, "");
    if (!root.contains("fps")) fail(name, "fps", "missing");
    if (!root["fps"].is_number() || root["fps"].get<double>() != double(kFps))
        fail(name, "fps", "must be 20 (the model's frame rate; trajectories are not resampled)");
    const bool sparse = root.contains("keyframes");
    if (sparse == root.contains("frames"))
        fail(name, "", "needs exactly one of \"keyframes\" and \"frames\"");

    TrajectoryConstraint out;
    out.frames = frames;
    out.xyz.assign(3 * size_t(frames), 0.0f);
    out.mask.assign(size_t(frames), 0);
    if (sparse)
        parseKeyframes(root["keyframes"], out, name);
    else
        parseFrames(root["frames"], out, name);
    bool any = false;
    for (uint8_t m : out.mask) any = any || m;
    if (!any) fail(name, sparse ? "keyframes" : "frames", "constrains no frame");
    return out;
}

TrajectoryConstraint readTrajectory(const std::filesystem::path& path, int frames) {
    return parseTrajectory(readFileLimited(path, kMaxTrajectoryBytes), frames, path.string());
}

std::string formatTrajectory(const TrajectoryConstraint& t, TrajectoryLayout layout,
                             const std::string& what) {
    validate(t, what);
    json root = json::object();
    root["fps"] = int(kFps);
    // Values go out as doubles (17 significant digits), so each float reads back exactly.
    const auto point = [&](int f) {
        return json::array({double(t.xyz[3 * size_t(f)]), double(t.xyz[3 * size_t(f) + 1]),
                            double(t.xyz[3 * size_t(f) + 2])});
    };
    if (layout == TrajectoryLayout::kKeyframes) {
        json keys = json::array();
        for (int f = 0; f < t.frames; ++f) {
            if (!t.mask[size_t(f)]) continue;
            const json p = point(f);
            keys.push_back(
                {{"t", double(f) / double(kFps)}, {"x", p[0]}, {"y", p[1]}, {"z", p[2]}});
        }
        root["keyframes"] = std::move(keys);
    } else {
        // Trailing unconstrained frames are left out: a shorter array leaves them unconstrained.
        int last = t.frames - 1;
        while (!t.mask[size_t(last)]) --last;
        json frames = json::array();
        for (int f = 0; f <= last; ++f) frames.push_back(t.mask[size_t(f)] ? point(f) : json());
        root["frames"] = std::move(frames);
    }
    return root.dump(1) + "\n";
}

void writeTrajectory(const std::filesystem::path& path, const TrajectoryConstraint& t,
                     TrajectoryLayout layout) {
    writeFileAtomically(path, formatTrajectory(t, layout, path.string()));
}

}  // namespace come
