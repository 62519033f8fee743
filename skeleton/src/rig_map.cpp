#include "come/skeleton/rig_map.hpp"
#include "come/skeleton/json_fields.hpp"

#include <cmath>
#include <set>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "come/skeleton/atomic_file.hpp"

namespace come {

namespace {

using nlohmann::json;

constexpr size_t kMaxRigMapBytes = 64 * 1024;

using json_fields::checkKeys;
using json_fields::fail;

std::string jointNameField(const json& value, const std::string& name, const std::string& field) {
    if (!value.is_string()) fail(name, field, "must be a joint name (string)");
    const std::string s = value.get<std::string>();
    if (s.empty() || s.size() > 256) fail(name, field, "joint name must have 1..256 characters");
    return s;
}

int smplIndex(const std::string& jointName) {
    for (int j = 0; j < kNumJoints; ++j)
        if (come::jointName(j) == jointName) return j;
    return -1;
}

}  // namespace

RigMap parseRigMap(std::string_view text, const std::string& name) {
    if (text.size() > kMaxRigMapBytes)
        fail(name, "", "rig map larger than " + std::to_string(kMaxRigMapBytes) + " bytes");
    // A map nests three levels (joints.spine1.t); a duplicate key would silently win.
    const json root = json_fields::parseStrict(text, name, 8);
    if (!root.is_object()) fail(name, "", "the rig map must be a JSON object");
    checkKeys(root, {"format", "version", "name", "units_to_metres", "up_axis", "pelvis", "joints"},
              name, "");
    for (const char* required :
         {"format", "version", "units_to_metres", "up_axis", "pelvis", "joints"})
        if (!root.contains(required)) fail(name, required, "missing");

    if (!root["format"].is_string() || root["format"].get<std::string>() != "come-rig-map")
        fail(name, "format", "must be \"come-rig-map\"");
    if (!root["version"].is_number_integer() || root["version"].get<int64_t>() != 1)
        fail(name, "version", "must be 1");

    RigMap map;
    if (root.contains("name")) {
        if (!root["name"].is_string() || root["name"].get<std::string>().size() > 256)
            fail(name, "name", "must be a string of at most 256 characters");
        map.name = root["name"].get<std::string>();
    }
    const json& units = root["units_to_metres"];
    if (!units.is_number()) fail(name, "units_to_metres", "must be a number");
    map.unitsToMetres = units.get<double>();
    if (!std::isfinite(map.unitsToMetres) || map.unitsToMetres <= 0.0 || map.unitsToMetres > 1000.0)
        fail(name, "units_to_metres", "must be in (0, 1000]");
    const json& up = root["up_axis"];
    if (!up.is_string() || (up.get<std::string>() != "Y" && up.get<std::string>() != "Z"))
        fail(name, "up_axis", "must be \"Y\" or \"Z\"");
    map.upAxis = up.get<std::string>()[0];
    map.joints[kPelvis].from = jointNameField(root["pelvis"], name, "pelvis");

    const json& joints = root["joints"];
    if (!joints.is_object()) fail(name, "joints", "must be an object keyed by SMPL joint names");
    std::array<bool, kNumJoints> seen{};
    seen[kPelvis] = true;
    for (const auto& item : joints.items()) {
        const std::string field = "joints." + item.key();
        const int j = smplIndex(item.key());
        if (j < 0) fail(name, field, "not one of HumanML3D's 22 joint names");
        if (j == kPelvis) fail(name, field, "the pelvis is given by the top-level \"pelvis\"");
        seen[j] = true;
        RigJointSource& source = map.joints[j];
        const json& value = item.value();
        if (value.is_string()) {
            source.from = jointNameField(value, name, field);
            continue;
        }
        if (!value.is_object())
            fail(name, field, "must be a joint name or {\"from\", \"to\", \"t\"}");
        checkKeys(value, {"from", "to", "t"}, name, field + ".");
        for (const char* required : {"from", "to", "t"})
            if (!value.contains(required)) fail(name, field + "." + required, "missing");
        source.from = jointNameField(value["from"], name, field + ".from");
        source.to = jointNameField(value["to"], name, field + ".to");
        if (source.to == source.from) fail(name, field + ".to", "must differ from \"from\"");
        if (!value["t"].is_number()) fail(name, field + ".t", "must be a number");
        const double t = value["t"].get<double>();
        if (!std::isfinite(t) || t < 0.0 || t > 1.0) fail(name, field + ".t", "must be in [0, 1]");
        source.t = static_cast<float>(t);
    }
    for (int j = 0; j < kNumJoints; ++j)
        if (!seen[j]) fail(name, "joints." + std::string(jointName(j)), "missing");
    return map;
}

RigMap readRigMap(const std::filesystem::path& path) {
    return parseRigMap(readFileLimited(path, kMaxRigMapBytes), path.string());
}

BoundRigMap bindRigMap(const RigMap& map, const std::vector<std::string>& names,
                       const std::string& what) {
    const auto find = [&](const std::string& joint) {
        for (size_t i = 0; i < names.size(); ++i)
            if (names[i] == joint) return static_cast<int>(i);
        return -1;
    };
    BoundRigMap bound;
    std::string missing;
    for (int j = 0; j < kNumJoints; ++j) {
        const RigJointSource& source = map.joints[j];
        bound.from[j] = find(source.from);
        bound.to[j] = source.to.empty() ? -1 : find(source.to);
        bound.t[j] = source.t;
        if (bound.from[j] < 0)
            missing += std::string(missing.empty() ? "" : ", ") + std::string(jointName(j)) +
                       " needs \"" + source.from + "\"";
        if (!source.to.empty() && bound.to[j] < 0)
            missing += std::string(missing.empty() ? "" : ", ") + std::string(jointName(j)) +
                       " needs \"" + source.to + "\"";
    }
    if (!missing.empty())
        throw std::runtime_error(what + ": rig map \"" + map.name +
                                 "\" does not fit this skeleton: " + missing);
    bound.scale = static_cast<float>(map.unitsToMetres);
    bound.upAxis = map.upAxis;
    return bound;
}

void applyRigMap(const BoundRigMap& map, const std::vector<glm::vec3>& source, glm::vec3* out) {
    for (int j = 0; j < kNumJoints; ++j) {
        glm::vec3 p = source.at(static_cast<size_t>(map.from[j]));
        if (map.to[j] >= 0) p += (source.at(static_cast<size_t>(map.to[j])) - p) * map.t[j];
        p *= map.scale;
        // Z up (x, y, z) -> Y up (x, z, -y): a right-handed turn about X.
        if (map.upAxis == 'Z') p = glm::vec3(p.x, p.z, -p.y);
        out[j] = p;
    }
}

}  // namespace come
