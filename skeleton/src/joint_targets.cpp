#include "come/skeleton/joint_targets.hpp"

#include <cmath>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "come/skeleton/atomic_file.hpp"
#include "come/skeleton/humanml3d.hpp"
#include "come/skeleton/json_fields.hpp"
#include "come/skeleton/npy.hpp"

namespace come {

namespace {

using json_fields::checkKeys;
using json_fields::fail;
using json_fields::finiteNumber;
using nlohmann::json;

// Root object, the targets / poses array, one entry, a position: nothing deeper.
constexpr int kMaxDepth = 4;
constexpr double kMaxCoordinate = 1000.0;  // metres, as trajectories

int frameAt(const json& entry, int frames, const std::string& name, const std::string& at) {
    if (!entry.contains("t")) fail(name, at + ".t", "missing");
    return json_fields::frameAtSeconds(finiteNumber(entry["t"], name, at + ".t"), frames, name,
                                       at + ".t");
}

float weightOf(const json& entry, const std::string& name, const std::string& at) {
    if (!entry.contains("weight")) return 1.0f;
    const double w = finiteNumber(entry["weight"], name, at + ".weight");
    if (!(w > 0.0) || w > kMaxTargetWeight)
        fail(name, at + ".weight", "must be in (0, " + std::to_string(int(kMaxTargetWeight)) + "]");
    return float(w);
}

TargetSpace spaceOf(const json& entry, TargetSpace fallback, const std::string& name,
                    const std::string& at) {
    if (!entry.contains("space")) return fallback;
    const json& s = entry["space"];
    if (s == "world") return TargetSpace::kWorld;
    if (s == "body") return TargetSpace::kBody;
    fail(name, at + ".space", "must be \"world\" or \"body\"");
}

void parseTargets(const json& list, int frames, const std::string& name,
                  std::vector<JointTarget>& out) {
    if (!list.is_array()) fail(name, "targets", "must be an array of {t, joint, position}");
    if (list.size() > kMaxJointTargets)
        fail(name, "targets", "more than " + std::to_string(kMaxJointTargets) + " targets");
    for (size_t i = 0; i < list.size(); ++i) {
        const std::string at = "targets[" + std::to_string(i) + "]";
        const json& e = list[i];
        if (!e.is_object()) fail(name, at, "must be an object {t, joint, position}");
        checkKeys(e, {"t", "joint", "position", "weight", "space", "horizontal"}, name, at + ".");
        JointTarget t;
        t.frame = frameAt(e, frames, name, at);
        if (!e.contains("joint")) fail(name, at + ".joint", "missing");
        if (!e["joint"].is_string()) fail(name, at + ".joint", "must be a joint name");
        t.joint = jointIndex(e["joint"].get<std::string>());
        if (t.joint < 0)
            fail(name, at + ".joint",
                 "unknown joint '" + e["joint"].get<std::string>() +
                     "' (pelvis, l_hip, r_hip, spine1, l_knee, r_knee, spine2, l_ankle, r_ankle, "
                     "spine3, l_foot, r_foot, neck, l_collar, r_collar, head, l_shoulder, "
                     "r_shoulder, l_elbow, r_elbow, l_wrist, r_wrist)");
        if (!e.contains("position")) fail(name, at + ".position", "missing");
        const json& p = e["position"];
        if (!p.is_array() || p.size() != 3) fail(name, at + ".position", "must be [x, y, z]");
        for (int k = 0; k < 3; ++k) {
            const std::string field = at + ".position[" + std::to_string(k) + "]";
            const double v = finiteNumber(p[size_t(k)], name, field);
            if (std::fabs(v) > kMaxCoordinate) fail(name, field, "must be within +-1000 m");
            t.position[k] = float(v);
        }
        t.weight = weightOf(e, name, at);
        t.space = spaceOf(e, TargetSpace::kWorld, name, at);
        if (e.contains("horizontal")) {
            if (!e["horizontal"].is_boolean())
                fail(name, at + ".horizontal", "must be true or false");
            t.horizontal = e["horizontal"].get<bool>();
        }
        out.push_back(t);
    }
}

void parsePoses(const json& list, int frames, const std::string& name,
                const std::filesystem::path& baseDir, std::vector<JointTarget>& out) {
    if (!list.is_array()) fail(name, "poses", "must be an array of {t, clip, frame}");
    if (list.size() > size_t(kMaxTargetPoses))
        fail(name, "poses", "more than " + std::to_string(kMaxTargetPoses) + " poses");
    for (size_t i = 0; i < list.size(); ++i) {
        const std::string at = "poses[" + std::to_string(i) + "]";
        const json& e = list[i];
        if (!e.is_object()) fail(name, at, "must be an object {t, clip, frame}");
        checkKeys(e, {"t", "clip", "frame", "weight", "space"}, name, at + ".");
        const int frame = frameAt(e, frames, name, at);
        if (!e.contains("clip") || !e["clip"].is_string() || e["clip"].get<std::string>().empty())
            fail(name, at + ".clip", "must name a feature .npy file");
        if (!e.contains("frame") || !e["frame"].is_number_integer())
            fail(name, at + ".frame", "must be the source clip's frame (an integer)");
        const std::filesystem::path clipPath = baseDir / e["clip"].get<std::string>();
        FeatureClip source;
        try {
            source = readFeatureClip(clipPath);
        } catch (const std::exception& error) {
            fail(name, at + ".clip", error.what());
        }
        const int64_t sourceFrame = e["frame"].get<int64_t>();
        if (sourceFrame < 0 || sourceFrame >= source.frames)
            fail(name, at + ".frame",
                 std::to_string(sourceFrame) + " is outside " + clipPath.string() +
                     "'s frames 0.." + std::to_string(source.frames - 1));
        try {
            for (const JointTarget& t :
                 poseTargets(source, int(sourceFrame), frame, weightOf(e, name, at),
                             spaceOf(e, TargetSpace::kBody, name, at)))
                out.push_back(t);
        } catch (const std::runtime_error& error) {
            fail(name, at + ".clip", error.what());
        }
    }
}

}  // namespace

int jointIndex(std::string_view name) {
    for (int j = 0; j < kNumJoints; ++j)
        if (jointName(j) == name) return j;
    return -1;
}

std::vector<JointTarget> poseTargets(const FeatureClip& source, int sourceFrame, int frame,
                                     float weight, TargetSpace space) {
    if (sourceFrame < 0 || sourceFrame >= source.frames)
        throw std::invalid_argument("poseTargets: source frame outside the clip");
    std::vector<JointTarget> out;
    if (space == TargetSpace::kWorld) {
        const JointClip joints = jointsFromFeatures(source);
        for (int j = 0; j < kNumJoints; ++j)
            out.push_back({frame, j, joints.at(sourceFrame, j), weight, false, space});
        return out;
    }
    const FeatureClip one = [&] {
        FeatureClip c(1);
        std::copy(source.frame(sourceFrame), source.frame(sourceFrame) + kFeatureDim,
                  c.values.begin());
        return c;
    }();
    jointsFromFeatures(one);  // the same checks as the world case (finite values)
    const float* row = one.frame(0);
    out.push_back(
        {frame, 0, glm::vec3(0.0f, row[columns::kRootHeight], 0.0f), weight, false, space});
    for (int j = 1; j < kNumJoints; ++j) {
        const float* ric = row + columns::kJointPositions + 3 * (j - 1);
        out.push_back({frame, j, glm::vec3(ric[0], ric[1], ric[2]), weight, false, space});
    }
    return out;
}

std::vector<JointTarget> parseJointTargets(std::string_view text, int frames,
                                           const std::string& name,
                                           const std::filesystem::path& baseDir) {
    if (frames < 1 || frames > (1 << 16))
        throw std::invalid_argument(name + ": clip length out of range");
    if (text.size() > kMaxJointTargetsBytes)
        fail(name, "", "larger than " + std::to_string(kMaxJointTargetsBytes) + " bytes");
    const json root = json_fields::parseStrict(text, name, kMaxDepth);
    if (!root.is_object()) fail(name, "", "a targets file must be a JSON object");
    checkKeys(root, {"fps", "targets", "poses"}, name, "");
    if (!root.contains("fps")) fail(name, "fps", "missing");
    if (!root["fps"].is_number() || root["fps"].get<double>() != double(kFps))
        fail(name, "fps", "must be 20 (the model's frame rate)");
    if (!root.contains("targets") && !root.contains("poses"))
        fail(name, "", "needs \"targets\" or \"poses\"");
    std::vector<JointTarget> out;
    if (root.contains("targets")) parseTargets(root["targets"], frames, name, out);
    if (root.contains("poses")) parsePoses(root["poses"], frames, name, baseDir, out);
    if (out.empty()) fail(name, "", "no target");
    if (out.size() > kMaxJointTargets)
        fail(name, "", "more than " + std::to_string(kMaxJointTargets) + " targets in all");
    return out;
}

std::vector<JointTarget> readJointTargets(const std::filesystem::path& path, int frames) {
    return parseJointTargets(readFileLimited(path, kMaxJointTargetsBytes), frames, path.string(),
                             path.parent_path());
}

}  // namespace come
