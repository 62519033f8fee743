// Automatic and JSON joint maps.
#include "come/skeleton/joint_map.hpp"

#include <algorithm>
#include <cctype>
#include <set>
#include <stdexcept>
#include <vector>

#include <nlohmann/json.hpp>

#include "come/skeleton/atomic_file.hpp"
#include "come/skeleton/joint_map_topology.hpp"
#include "come/skeleton/json_fields.hpp"

namespace come {
namespace {

enum Side { kCentre, kLeft, kRight };

struct Parsed {
    Side side = kCentre;
    std::string key;          // the name's words without side and rig prefixes, lowercase
    std::string keyNoDigits;  // the same without digits ("neck01" -> "neck")
};

// Splits "mixamorig:LeftUpLeg", "thigh_l", "UpperArm_L", "Bip01 L Thigh" into lowercase words
// (separators and camelCase boundaries), drops rig prefixes, and pulls out the side.
Parsed parseName(std::string_view name) {
    const size_t bar = name.find_last_of("|:");  // "Armature|Hips", "mixamorig:Hips"
    if (bar != std::string_view::npos) name = name.substr(bar + 1);
    std::vector<std::string> words;
    std::string word;
    auto flush = [&] {
        if (!word.empty()) words.push_back(word);
        word.clear();
    };
    for (size_t i = 0; i < name.size(); ++i) {
        const unsigned char c = static_cast<unsigned char>(name[i]);
        if (!std::isalnum(c)) {
            flush();
            continue;
        }
        const bool upper = std::isupper(c);
        const bool prevLower = i > 0 && (std::islower(static_cast<unsigned char>(name[i - 1])) ||
                                         std::isdigit(static_cast<unsigned char>(name[i - 1])));
        const bool nextLower =
            i + 1 < name.size() && std::islower(static_cast<unsigned char>(name[i + 1]));
        const bool prevUpper = i > 0 && std::isupper(static_cast<unsigned char>(name[i - 1]));
        if (upper && (prevLower || (prevUpper && nextLower))) flush();
        if (std::isdigit(c) && i > 0 && std::isalpha(static_cast<unsigned char>(name[i - 1])))
            flush();
        word.push_back(static_cast<char>(std::tolower(c)));
    }
    flush();
    static const std::set<std::string> prefixes = {
        "def", "jnt",   "joint",  "bone",      "m",  "avg",  "smpl", "armature",
        "bip", "bip01", "bip001", "mixamorig", "cc", "base", "b"};
    Parsed p;
    std::vector<std::string> kept;
    for (size_t i = 0; i < words.size(); ++i) {
        const std::string& w = words[i];
        if (w == "l" || w == "left") {
            p.side = kLeft;
            continue;
        }
        if (w == "r" || w == "right") {
            p.side = kRight;
            continue;
        }
        // Prefixes only count before the body-part words ("m_avg_L_Hip", "Bip01 L Thigh").
        if (kept.empty() && (prefixes.count(w) || w.rfind("mixamorig", 0) == 0)) continue;
        if (kept.empty() && std::all_of(w.begin(), w.end(), ::isdigit) && !words.empty() &&
            i + 1 < words.size())
            continue;  // "01" after "bip"
        kept.push_back(w);
    }
    for (const auto& w : kept) p.key += w;
    for (char c : p.key)
        if (!std::isdigit(static_cast<unsigned char>(c))) p.keyNoDigits.push_back(c);
    return p;
}

struct Candidates {
    std::vector<Parsed> parsed;
    // Bones whose key (or digit-free key) is one of `keys` on `side`, shallowest first.
    std::vector<int> find(const Skeleton& s, Side side,
                          std::initializer_list<const char*> keys) const {
        std::vector<int> out;
        for (const char* k : keys) {
            for (int pass = 0; pass < 2 && out.empty(); ++pass)
                for (size_t b = 0; b < parsed.size(); ++b) {
                    const Parsed& p = parsed[b];
                    if (p.side != side) continue;
                    if ((pass == 0 ? p.key : p.keyNoDigits) == k)
                        out.push_back(static_cast<int>(b));
                }
            if (!out.empty()) break;
        }
        std::stable_sort(out.begin(), out.end(),
                         [&](int a, int b) { return s.depth(a) < s.depth(b); });
        return out;
    }
    int first(const Skeleton& s, Side side, std::initializer_list<const char*> keys) const {
        const auto v = find(s, side, keys);
        return v.empty() ? -1 : v.front();
    }
};

int descendantOr(const Skeleton& s, const std::vector<int>& bones, int ancestor) {
    for (int b : bones)
        if (ancestor < 0 || s.isAncestor(ancestor, b)) return b;
    return -1;
}

void guessSide(const Skeleton& s, const Candidates& c, Side side, JointMap& map) {
    const bool left = side == kLeft;
    const int hip = left ? kLeftHip : kRightHip, knee = left ? kLeftKnee : kRightKnee,
              ankle = left ? kLeftAnkle : kRightAnkle, foot = left ? kLeftFoot : kRightFoot,
              collar = left ? kLeftCollar : kRightCollar,
              shoulder = left ? kLeftShoulder : kRightShoulder,
              elbow = left ? kLeftElbow : kRightElbow, wrist = left ? kLeftWrist : kRightWrist;
    const int pelvis = map.bone[kPelvis];
    map.bone[hip] =
        descendantOr(s, c.find(s, side, {"upleg", "upperleg", "thigh", "hip", "femur"}), pelvis);
    map.bone[knee] = descendantOr(
        s, c.find(s, side, {"knee", "lowerleg", "calf", "shin", "leg", "tibia"}), map.bone[hip]);
    // "Foot" is the ankle where no bone is called ankle (Mixamo, Unreal, Bandai), the toes in SMPL.
    const auto ankles = c.find(s, side, {"ankle"});
    if (!ankles.empty()) {
        map.bone[ankle] = descendantOr(s, ankles, map.bone[knee]);
        map.bone[foot] = descendantOr(
            s, c.find(s, side, {"foot", "toebase", "toe", "toes", "ball"}), map.bone[ankle]);
    } else {
        map.bone[ankle] = descendantOr(s, c.find(s, side, {"foot"}), map.bone[knee]);
        map.bone[foot] =
            descendantOr(s, c.find(s, side, {"toebase", "toe", "toes", "ball"}), map.bone[ankle]);
    }
    // "Shoulder" is the collar where an upper arm is named separately (Mixamo, Bandai), the
    // upper arm in SMPL (which calls the collar "collar").
    const auto collars = c.find(s, side, {"collar", "clavicle"});
    const auto uppers = c.find(s, side, {"upperarm", "arm"});
    if (!uppers.empty()) {
        map.bone[collar] =
            descendantOr(s, collars.empty() ? c.find(s, side, {"shoulder"}) : collars, -1);
        map.bone[shoulder] = descendantOr(s, uppers, map.bone[collar]);
    } else {
        map.bone[collar] = descendantOr(s, collars, -1);
        map.bone[shoulder] = descendantOr(s, c.find(s, side, {"shoulder"}), map.bone[collar]);
    }
    map.bone[elbow] =
        descendantOr(s, c.find(s, side, {"elbow", "forearm", "lowerarm"}), map.bone[shoulder]);
    map.bone[wrist] = descendantOr(s, c.find(s, side, {"wrist", "hand"}), map.bone[elbow]);
}

}  // namespace

void spreadSpine(const std::vector<int>& chain, JointMap& map) {
    const size_t n = chain.size();
    if (n >= 3) {
        map.bone[kSpine1] = chain[0];
        map.bone[kSpine2] = chain[n / 2];
        map.bone[kSpine3] = chain[n - 1];
    } else if (n == 2) {
        map.bone[kSpine1] = chain[0];
        map.bone[kSpine3] = chain[1];
    } else if (n == 1) {
        map.bone[kSpine3] = chain[0];
    }
}

bool isOptionalJoint(int j) {
    return j == kSpine1 || j == kSpine2 || j == kSpine3 || j == kLeftFoot || j == kRightFoot ||
           j == kLeftCollar || j == kRightCollar || j == kNeck || j == kHead;
}

int mappedParentJoint(const JointMap& map, int joint) {
    for (int p = kJointParents[joint]; p >= 0; p = kJointParents[p])
        if (map.bone[p] >= 0) return p;
    return -1;
}

JointMap guessJointMap(const Skeleton& s) {
    Candidates c;
    for (const Bone& b : s.bones) c.parsed.push_back(parseName(b.name));
    JointMap map;
    map.bone[kPelvis] = c.first(s, kCentre, {"pelvis", "hips", "hip"});
    guessSide(s, c, kLeft, map);
    guessSide(s, c, kRight, map);
    map.bone[kNeck] = descendantOr(s, c.find(s, kCentre, {"neck"}), map.bone[kPelvis]);
    map.bone[kHead] = descendantOr(s, c.find(s, kCentre, {"head"}),
                                   map.bone[kNeck] >= 0 ? map.bone[kNeck] : map.bone[kPelvis]);
    // Spine: the bones strictly between the pelvis and the chest (the common ancestor of the
    // neck and the collars/upper arms) are spread over spine1..spine3.
    const int pelvis = map.bone[kPelvis];
    int top = map.bone[kNeck] >= 0 ? map.bone[kNeck] : map.bone[kHead];
    const int armL = map.bone[kLeftCollar] >= 0 ? map.bone[kLeftCollar] : map.bone[kLeftShoulder];
    if (pelvis >= 0 && top >= 0 && s.isAncestor(pelvis, top)) {
        std::vector<int> chain;  // pelvis (exclusive) .. top (exclusive), bottom first
        for (int b = s.bones[top].parent; b >= 0 && b != pelvis; b = s.bones[b].parent)
            chain.push_back(b);
        std::reverse(chain.begin(), chain.end());
        // The chest is the deepest chain bone that is also an ancestor of the arm.
        if (armL >= 0)
            while (!chain.empty() && !s.isAncestor(chain.back(), armL)) chain.pop_back();
        spreadSpine(chain, map);
    }
    return map;
}

void validateJointMap(const JointMap& map, const Skeleton& s, const std::string& what) {
    std::string missing;
    for (int j = 0; j < kNumJoints; ++j) {
        if (map.bone[j] < -1 || map.bone[j] >= static_cast<int>(s.bones.size()))
            throw std::runtime_error(what + ": joint '" + std::string(jointName(j)) +
                                     "' bone index out of range");
        if (map.bone[j] < 0 && !isOptionalJoint(j))
            missing += std::string(missing.empty() ? "" : ", ") + std::string(jointName(j));
    }
    if (map.bone[kSpine1] < 0 && map.bone[kSpine2] < 0 && map.bone[kSpine3] < 0)
        missing += std::string(missing.empty() ? "" : ", ") + "spine1|spine2|spine3";
    if (map.bone[kNeck] < 0 && map.bone[kHead] < 0)
        missing += std::string(missing.empty() ? "" : ", ") + "neck|head";
    if (!missing.empty())
        throw std::runtime_error(what + ": no bone found for " + missing +
                                 " (give a joint map JSON: {\"l_hip\": \"BoneName\", ...})");
    std::set<int> used;
    for (int j = 0; j < kNumJoints; ++j) {
        if (map.bone[j] < 0) continue;
        if (!used.insert(map.bone[j]).second)
            throw std::runtime_error(what + ": bone '" + s.bones[map.bone[j]].name +
                                     "' is mapped to two joints (one is '" +
                                     std::string(jointName(j)) + "')");
        const int p = mappedParentJoint(map, j);
        if (p >= 0 && !s.isAncestor(map.bone[p], map.bone[j]))
            throw std::runtime_error(what + ": joint '" + std::string(jointName(j)) +
                                     "' -> bone '" + s.bones[map.bone[j]].name +
                                     "' does not descend from '" + std::string(jointName(p)) +
                                     "' -> bone '" + s.bones[map.bone[p]].name + "'");
    }
}

namespace {

bool isValid(const JointMap& map, const Skeleton& skeleton) {
    try {
        validateJointMap(map, skeleton, "");
        return true;
    } catch (const std::runtime_error&) {
        return false;
    }
}

}  // namespace

JointMap proposedJointMap(const Skeleton& skeleton) {
    const JointMap byName = guessJointMap(skeleton);
    if (isValid(byName, skeleton)) return byName;
    const JointMap byShape = topologyJointMap(skeleton);
    return isValid(byShape, skeleton) ? byShape : byName;
}

JointMap autoJointMap(const Skeleton& skeleton, const std::string& what) {
    const JointMap map = proposedJointMap(skeleton);
    validateJointMap(map, skeleton, what);
    return map;
}

BoneSide boneSideFromName(std::string_view name) {
    switch (parseName(name).side) {
        case kLeft:
            return BoneSide::kLeft;
        case kRight:
            return BoneSide::kRight;
        default:
            return BoneSide::kNone;
    }
}

std::string jointMapToJson(const JointMap& map, const Skeleton& skeleton) {
    nlohmann::ordered_json j = nlohmann::ordered_json::object();
    for (int joint = 0; joint < kNumJoints; ++joint) {
        const int b = map.bone[joint];
        const std::string key(jointName(joint));
        if (b >= 0 && b < static_cast<int>(skeleton.bones.size()))
            j[key] = skeleton.bones[b].name;
        else
            j[key] = nullptr;
    }
    return j.dump(2) + "\n";
}

JointMap jointMapFromJson(std::string_view text, const Skeleton& skeleton,
                          const std::string& what) {
    if (text.size() > (1u << 20)) throw std::runtime_error(what + ": joint map larger than 1 MiB");
    // A duplicate key would silently override the first mapping of that joint.
    const nlohmann::json doc = json_fields::parseStrict(text, what, 8);
    if (!doc.is_object()) throw std::runtime_error(what + ": a joint map must be a JSON object");
    JointMap map = proposedJointMap(skeleton);
    for (auto it = doc.begin(); it != doc.end(); ++it) {
        int joint = -1;
        for (int j = 0; j < kNumJoints; ++j)
            if (jointName(j) == it.key()) joint = j;
        if (joint < 0)
            throw std::runtime_error(what + ": unknown joint '" + it.key() +
                                     "' (use HumanML3D names: pelvis, l_hip, ..., r_wrist)");
        if (it.value().is_null()) {
            map.bone[joint] = -1;
            continue;
        }
        if (!it.value().is_string())
            throw std::runtime_error(what + ": joint '" + it.key() +
                                     "' must map to a bone name or null");
        const std::string bone = it.value().get<std::string>();
        const int b = skeleton.find(bone);
        if (b < 0)
            throw std::runtime_error(what + ": joint '" + it.key() + "' names bone '" + bone +
                                     "', which the character lacks");
        // A bone given explicitly takes over from any joint the automatic map gave it to.
        for (int& other : map.bone)
            if (other == b) other = -1;
        map.bone[joint] = b;
    }
    // Explicit entries are authoritative; recheck the whole.
    for (auto it = doc.begin(); it != doc.end(); ++it) {
        if (!it.value().is_string()) continue;
        int count = 0;
        for (auto jt = doc.begin(); jt != doc.end(); ++jt)
            if (jt.value().is_string() && jt.value() == it.value()) ++count;
        if (count > 1)
            throw std::runtime_error(what + ": bone '" + it.value().get<std::string>() +
                                     "' is given to two joints");
    }
    validateJointMap(map, skeleton, what);
    return map;
}

JointMap readJointMap(const std::string& path, const Skeleton& skeleton) {
    return jointMapFromJson(readFileLimited(path, 1u << 20), skeleton, path);
}

}  // namespace come
