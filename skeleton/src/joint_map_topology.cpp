// Joint maps from the skeleton's shape (joint_map_topology.hpp).
#include "come/skeleton/joint_map_topology.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

namespace come {
namespace {

struct Shape {
    const Skeleton& s;
    std::vector<std::vector<int>> children;
    std::vector<int> size;    // bones in the subtree, itself included
    std::vector<int> height;  // the longest path down (0 for a leaf)
    std::vector<glm::vec3> position;

    explicit Shape(const Skeleton& skeleton)
        : s(skeleton),
          children(skeleton.bones.size()),
          size(skeleton.bones.size(), 1),
          height(skeleton.bones.size(), 0) {
        for (size_t b = 0; b < s.bones.size(); ++b)
            if (s.bones[b].parent >= 0) children[s.bones[b].parent].push_back(int(b));
        // Parents precede children, so one backward pass sums every subtree.
        for (size_t b = s.bones.size(); b-- > 0;) {
            const int p = s.bones[b].parent;
            if (p < 0) continue;
            size[p] += size[b];
            height[p] = std::max(height[p], height[b] + 1);
        }
        for (const glm::mat4& g : s.restGlobals()) position.push_back(glm::vec3(g[3]));
    }

    // A limb: a bone with at least one bone below it (a leaf is a helper or an end marker).
    std::vector<int> limbChildren(int b) const {
        std::vector<int> out;
        for (int c : children[b])
            if (size[c] >= 2) out.push_back(c);
        return out;
    }
    // Rest-pose length down the longest branch from `b`.
    float chainLength(int b) const {
        const std::vector<int> c = chain(b, false);
        float length = 0.0f;
        for (size_t i = 1; i < c.size(); ++i)
            length += glm::length(position[c[i]] - position[c[i - 1]]);
        return length;
    }
    // Two limbs that mirror each other: about as deep and as long (one may carry an end bone or
    // a finger the other lacks, as exports often do).
    bool mirrorLike(int a, int b) const {
        if (std::abs(height[a] - height[b]) > 2) return false;
        const float la = chainLength(a), lb = chainLength(b);
        return std::max(la, lb) <= 1.3f * std::min(la, lb) + 1e-6f;
    }

    // Down the longest branch from `start`, ending at a leaf or, with `stopAtBranch`, at a bone
    // with two limbs below it (a hand with its fingers).
    std::vector<int> chain(int start, bool stopAtBranch) const {
        std::vector<int> out;
        for (int b = start;;) {
            out.push_back(b);
            if (children[b].empty()) break;
            if (stopAtBranch && limbChildren(b).size() >= 2) break;
            b = *std::max_element(children[b].begin(), children[b].end(), [&](int x, int y) {
                return std::make_pair(height[x], size[x]) < std::make_pair(height[y], size[y]);
            });
        }
        return out;
    }

    // Two limbs of `b` that mirror each other (the largest such pair), other than `exclude`.
    std::optional<std::pair<int, int>> symmetricPair(int b, int exclude, int minHeight) const {
        std::optional<std::pair<int, int>> best;
        int bestSize = 0;
        const auto limbs = limbChildren(b);
        for (size_t i = 0; i < limbs.size(); ++i)
            for (size_t j = i + 1; j < limbs.size(); ++j) {
                const int x = limbs[i], y = limbs[j];
                if (x == exclude || y == exclude || std::min(height[x], height[y]) < minHeight ||
                    !mirrorLike(x, y))
                    continue;
                const int pairSize = std::min(size[x], size[y]);
                if (!best || pairSize > bestSize) {
                    best = std::make_pair(x, y);
                    bestSize = pairSize;
                }
            }
        return best;
    }
};

struct Trunk {
    int pelvis = -1, spineChild = -1, chest = -1;
    std::pair<int, int> legs{-1, -1}, arms{-1, -1};
    int headChild = -1;
};

// The chest: down the spine's largest branch, the first bone with a symmetric pair of limbs.
bool findChest(const Shape& sh, Trunk& t) {
    for (int b = t.spineChild; b >= 0;) {
        if (const auto arms = sh.symmetricPair(b, -1, 1)) {
            t.chest = b;
            t.arms = *arms;
            for (int c : sh.children[b])  // the head: the largest other child
                if (c != arms->first && c != arms->second &&
                    (t.headChild < 0 || sh.size[c] > sh.size[t.headChild]))
                    t.headChild = c;
            return t.headChild >= 0;
        }
        int next = -1;
        for (int c : sh.children[b])
            if (next < 0 || sh.size[c] > sh.size[next]) next = c;
        b = next;
    }
    return false;
}

// The pelvis: the shallowest bone with a symmetric pair of legs (at least hip, knee, ankle) below
// it, directly or through one child, and a larger third limb holding the chest.
std::optional<Trunk> findTrunk(const Shape& sh) {
    std::vector<int> order(sh.s.bones.size());
    for (size_t b = 0; b < order.size(); ++b) order[b] = int(b);
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return sh.s.depth(a) < sh.s.depth(b); });
    for (int p : order) {
        const auto limbs = sh.limbChildren(p);
        if (limbs.size() < 2) continue;
        for (int spine : limbs) {
            Trunk t;
            t.pelvis = p;
            t.spineChild = spine;
            if (auto legs = sh.symmetricPair(p, spine, 2)) {
                t.legs = *legs;
            } else {
                for (int c : limbs)  // legs under a separate hip bone
                    if (c != spine)
                        if (auto below = sh.symmetricPair(c, -1, 2)) t.legs = *below;
            }
            if (t.legs.first < 0 || sh.size[spine] <= sh.size[t.legs.first]) continue;
            if (findChest(sh, t)) return t;
        }
    }
    return std::nullopt;
}

// The bone of chain[from..to) whose cumulative distance from chain[0] is nearest half the
// distance to chain[to] (the knee between hip and ankle, the elbow between shoulder and wrist).
int middleBone(const Shape& sh, const std::vector<int>& c, size_t from, size_t to) {
    if (from >= to) return -1;
    std::vector<float> dist(c.size(), 0.0f);
    for (size_t i = 1; i < c.size(); ++i)
        dist[i] = dist[i - 1] + glm::length(sh.position[c[i]] - sh.position[c[i - 1]]);
    const float half = 0.5f * (dist[0] + dist[to]);
    size_t best = from;
    for (size_t i = from; i < to; ++i)
        if (std::abs(dist[i] - half) < std::abs(dist[best] - half)) best = i;
    return c[best];
}

struct Leg {
    int hip = -1, knee = -1, ankle = -1, foot = -1;
};

Leg mapLeg(const Shape& sh, int start, const glm::vec3& up) {
    const std::vector<int> c = sh.chain(start, false);
    Leg leg;
    if (c.size() < 3) return leg;
    float lowest = glm::dot(sh.position[c[0]], up);
    for (int b : c) lowest = std::min(lowest, glm::dot(sh.position[b], up));
    const float length = glm::dot(sh.position[c[0]], up) - lowest;
    // The ankle is the first bone in the lowest fifth of the leg (it sits at about a tenth;
    // twist bones of the shin sit higher).
    size_t ankle = c.size() - 1;
    for (size_t i = 2; i < c.size(); ++i)
        if (glm::dot(sh.position[c[i]], up) - lowest < 0.2f * length) {
            ankle = i;
            break;
        }
    leg.hip = c[0];
    leg.ankle = c[ankle];
    leg.knee = middleBone(sh, c, 1, ankle);
    if (ankle + 1 < c.size()) leg.foot = c[ankle + 1];
    return leg;
}

struct Arm {
    int collar = -1, shoulder = -1, elbow = -1, wrist = -1;
};

Arm mapArm(const Shape& sh, int start) {
    const std::vector<int> c = sh.chain(start, true);  // ends at the fingers' branch, if any
    Arm arm;
    // Bones past the wrist (a lone finger, an end marker) hang on short segments: the wrist is
    // the last bone reached by a segment at least half as long as the arm's longest (the
    // forearm).
    std::vector<float> segment(c.size(), 0.0f);
    for (size_t i = 1; i < c.size(); ++i)
        segment[i] = glm::length(sh.position[c[i]] - sh.position[c[i - 1]]);
    const float longest = *std::max_element(segment.begin(), segment.end());
    size_t wrist = c.size() - 1;
    while (wrist > 0 && segment[wrist] < 0.5f * longest) --wrist;
    if (wrist < 2) return arm;
    arm.wrist = c[wrist];
    size_t shoulder = 0;
    if (wrist >= 3) {
        arm.collar = c[0];
        shoulder = 1;
    }
    arm.shoulder = c[shoulder];
    std::vector<int> fromShoulder(c.begin() + long(shoulder), c.end());
    arm.elbow = middleBone(sh, fromShoulder, 1, wrist - shoulder);
    return arm;
}

// The side a chain's names mark (the first bone that carries a marker), if any.
BoneSide chainSide(const Shape& sh, int start) {
    for (int b : sh.chain(start, false)) {
        const BoneSide side = boneSideFromName(sh.s.bones[b].name);
        if (side != BoneSide::kNone) return side;
    }
    return BoneSide::kNone;
}

// Orders a symmetric pair as (left, right): by names where both sides are marked and differ,
// else by the rest pose.
std::pair<int, int> leftRight(const Shape& sh, std::pair<int, int> pair, const glm::vec3& left) {
    const BoneSide a = chainSide(sh, pair.first), b = chainSide(sh, pair.second);
    if (a != BoneSide::kNone && b != BoneSide::kNone && a != b)
        return a == BoneSide::kLeft ? pair : std::make_pair(pair.second, pair.first);
    const auto lateral = [&](int start) {
        glm::vec3 sum(0.0f);
        const auto c = sh.chain(start, false);
        for (int bone : c) sum += sh.position[bone];
        return glm::dot(sum / float(c.size()), left);
    };
    return lateral(pair.first) >= lateral(pair.second) ? pair
                                                       : std::make_pair(pair.second, pair.first);
}

}  // namespace

JointMap topologyJointMap(const Skeleton& skeleton) {
    JointMap map;
    if (skeleton.bones.empty()) return map;
    const Shape sh(skeleton);
    const auto trunk = findTrunk(sh);
    if (!trunk) return map;
    const Trunk& t = *trunk;

    // Up: from the feet to the top of the head; forward: where the toes point.
    const auto tip = [&](int start) { return sh.position[sh.chain(start, false).back()]; };
    const glm::vec3 feet = 0.5f * (tip(t.legs.first) + tip(t.legs.second));
    glm::vec3 up = tip(t.headChild) - feet;
    if (glm::length(up) < 1e-6f) return map;
    up = glm::normalize(up);
    // Each leg mapped once; which one is left is decided below.
    const Leg legA = mapLeg(sh, t.legs.first, up), legB = mapLeg(sh, t.legs.second, up);
    glm::vec3 forward(0.0f);
    for (const Leg& leg : {legA, legB})
        if (leg.ankle >= 0 && leg.foot >= 0)
            forward += sh.position[leg.foot] - sh.position[leg.ankle];
    forward -= up * glm::dot(forward, up);
    if (glm::length(forward) < 1e-6f) forward = glm::vec3(0, 0, 1) - up * up.z;  // glTF faces +z
    if (glm::length(forward) < 1e-6f) return map;
    const glm::vec3 left = glm::normalize(glm::cross(up, glm::normalize(forward)));

    map.bone[kPelvis] = t.pelvis;
    const bool legsSwapped = leftRight(sh, t.legs, left).first != t.legs.first;
    const auto [armL, armR] = leftRight(sh, t.arms, left);
    for (const auto& [leg, isLeft] : {std::pair{legsSwapped ? legB : legA, true},
                                      std::pair{legsSwapped ? legA : legB, false}}) {
        map.bone[isLeft ? kLeftHip : kRightHip] = leg.hip;
        map.bone[isLeft ? kLeftKnee : kRightKnee] = leg.knee;
        map.bone[isLeft ? kLeftAnkle : kRightAnkle] = leg.ankle;
        map.bone[isLeft ? kLeftFoot : kRightFoot] = leg.foot;
    }
    for (const auto& [start, isLeft] : {std::pair{armL, true}, std::pair{armR, false}}) {
        const Arm arm = mapArm(sh, start);
        map.bone[isLeft ? kLeftCollar : kRightCollar] = arm.collar;
        map.bone[isLeft ? kLeftShoulder : kRightShoulder] = arm.shoulder;
        map.bone[isLeft ? kLeftElbow : kRightElbow] = arm.elbow;
        map.bone[isLeft ? kLeftWrist : kRightWrist] = arm.wrist;
    }
    // The spine: the bones from the pelvis's spine child to the chest, spread over spine1..3.
    std::vector<int> spine;
    for (int b = t.chest; b >= 0 && b != t.pelvis; b = skeleton.bones[b].parent) spine.push_back(b);
    std::reverse(spine.begin(), spine.end());
    spreadSpine(spine, map);
    // Neck and head: a chain of three or more ends in an end marker (HeadTop_End, HeadNub).
    std::vector<int> head = sh.chain(t.headChild, false);
    if (head.size() >= 3) head.pop_back();
    if (head.size() == 1) {
        map.bone[kHead] = head[0];
    } else {
        map.bone[kNeck] = head.front();
        map.bone[kHead] = head.back();
    }
    return map;
}

}  // namespace come
