#include "eval/content_measures.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <glm/geometric.hpp>

#include "come/skeleton/contact_sheet.hpp"

namespace come::eval {

namespace {

constexpr float kDegrees = 57.29577951308232f;
constexpr int kEndFrames = 10;  // half a second: the start and end facing
constexpr int kPathStride = 5;  // a quarter second: path length without the gait's sway
constexpr float kFootOffFloor = 0.05f;
constexpr float kSwingMetres = 0.08f;
constexpr float kReachMetres = 0.40f;
constexpr float kPunchReach = 0.30f, kPunchRearm = 0.20f, kPunchSpeed = 1.5f;
constexpr float kKickForward = 0.20f, kKickOtherFootLow = 0.10f;
constexpr float kSlashHandsApart = 0.20f, kSlashDrop = 0.50f;
constexpr int kSlashFrames = 10;
constexpr int kLeanHoldFrames = 5;

glm::vec3 flat(glm::vec3 v) {
    return {v.x, 0.0f, v.z};
}

glm::vec3 meanFacing(const std::vector<glm::vec3>& facing, int begin, int end) {
    glm::vec3 sum(0.0f);
    for (int f = begin; f < end; ++f) sum += facing[static_cast<size_t>(f)];
    const float len = glm::length(sum);
    return len > 1e-6f ? sum / len : glm::vec3(0, 0, 1);
}

// The body's left of a facing direction over the ground (+X for a body facing +Z).
glm::vec3 leftOf(glm::vec3 facing) {
    return {facing.z, 0.0f, -facing.x};
}

float signedAngle(glm::vec3 from, glm::vec3 to) {  // + from +Z toward +X (the left)
    return std::atan2(from.z * to.x - from.x * to.z, from.x * to.x + from.z * to.z);
}

float percentile(std::vector<float> values, float q) {
    std::sort(values.begin(), values.end());
    const size_t i = static_cast<size_t>(q * static_cast<float>(values.size() - 1));
    return values[i];
}

// Monotone runs of at least `amplitude` in a sequence (hysteresis, so jitter never counts).
class SwingCounter {
  public:
    explicit SwingCounter(float amplitude) : amplitude_(amplitude) {}
    void reset() { started_ = false; }
    void add(float x) {
        if (!started_) {
            started_ = true;
            anchor_ = extreme_ = x;
            direction_ = 0;
            return;
        }
        if (direction_ == 0) {
            if (std::fabs(x - anchor_) >= amplitude_) {
                direction_ = x > anchor_ ? 1 : -1;
                extreme_ = x;
                ++swings_;
            }
        } else if ((x - extreme_) * static_cast<float>(direction_) > 0.0f) {
            extreme_ = x;
        } else if (std::fabs(extreme_ - x) >= amplitude_) {
            direction_ = -direction_;
            extreme_ = x;
            ++swings_;
        }
    }
    int swings() const { return swings_; }

  private:
    float amplitude_;
    bool started_ = false;
    float anchor_ = 0, extreme_ = 0;
    int direction_ = 0, swings_ = 0;
};

}  // namespace

ContentMeasures measureContent(const JointClip& clip) {
    if (clip.frames < 2 || clip.positions.size() != static_cast<size_t>(clip.frames) * kNumJoints)
        throw std::invalid_argument("content measures: the clip needs at least 2 frames");
    for (const glm::vec3& p : clip.positions)
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
            throw std::invalid_argument("content measures: the clip has non-finite positions");
    const int n = clip.frames;
    ContentMeasures m;
    m.seconds = static_cast<float>(n) / kFps;

    std::vector<glm::vec3> facing(static_cast<size_t>(n));
    for (int f = 0; f < n; ++f) facing[static_cast<size_t>(f)] = facingDirection(clip, f);
    const int ends = std::min(n, kEndFrames);
    const glm::vec3 startFacing = meanFacing(facing, 0, ends);
    const glm::vec3 endFacing = meanFacing(facing, n - ends, n);
    m.turnDegrees = signedAngle(startFacing, endFacing) * kDegrees;

    const glm::vec3 net = flat(clip.at(n - 1, kPelvis) - clip.at(0, kPelvis));
    m.forward = glm::dot(net, startFacing);
    m.lateral = glm::dot(net, leftOf(startFacing));
    int previous = 0;
    for (int f = kPathStride; f < n; f += kPathStride) {
        m.path += glm::length(flat(clip.at(f, kPelvis) - clip.at(previous, kPelvis)));
        previous = f;
    }
    m.path += glm::length(flat(clip.at(n - 1, kPelvis) - clip.at(previous, kPelvis)));
    m.speed = m.path / m.seconds;
    m.straightness = m.path > 0.05f ? std::min(1.0f, glm::length(net) / m.path) : 0.0f;

    // The clip's floor: a low percentile of the lowest foot joint (robust to a stray frame).
    std::vector<float> lowest(static_cast<size_t>(n));
    for (int f = 0; f < n; ++f)
        lowest[static_cast<size_t>(f)] =
            std::min({clip.at(f, kLeftAnkle).y, clip.at(f, kRightAnkle).y, clip.at(f, kLeftFoot).y,
                      clip.at(f, kRightFoot).y});
    const float floor = percentile(lowest, 0.05f);
    auto footLow = [&](int f, bool right) {
        return std::min(clip.at(f, right ? kRightAnkle : kLeftAnkle).y,
                        clip.at(f, right ? kRightFoot : kLeftFoot).y) -
               floor;
    };

    int flight = 0, headRight = 0, headLeft = 0, headBoth = 0, reachRight = 0, reachLeft = 0;
    SwingCounter swingRight(kSwingMetres), swingLeft(kSwingMetres);
    bool punchArmed[2] = {true, true};
    float wristSpeed = 0, ankleSpeed = 0;
    std::vector<float> leanDown(static_cast<size_t>(n)), leanUp(static_cast<size_t>(n));
    for (int f = 0; f < n; ++f) {
        const glm::vec3 head = clip.at(f, kHead), pelvis = clip.at(f, kPelvis);
        const glm::vec3 chest = clip.at(f, kSpine3), neck = clip.at(f, kNeck);
        const glm::vec3 fwd = facing[static_cast<size_t>(f)], left = leftOf(fwd);
        if (footLow(f, false) > kFootOffFloor && footLow(f, true) > kFootOffFloor) ++flight;

        const bool rightUp = clip.at(f, kRightWrist).y > head.y;
        const bool leftUp = clip.at(f, kLeftWrist).y > head.y;
        headRight += rightUp;
        headLeft += leftUp;
        headBoth += rightUp && leftUp;
        const bool armsUp =
            clip.at(f, kRightWrist).y > chest.y && clip.at(f, kLeftWrist).y > chest.y;
        const bool armsDown =
            clip.at(f, kRightWrist).y < chest.y && clip.at(f, kLeftWrist).y < chest.y;

        for (int side = 0; side < 2; ++side) {
            const bool right = side == 1;
            const glm::vec3 wrist = clip.at(f, right ? kRightWrist : kLeftWrist);
            const glm::vec3 shoulder = clip.at(f, right ? kRightShoulder : kLeftShoulder);
            SwingCounter& swings = right ? swingRight : swingLeft;
            const glm::vec3 elbow = clip.at(f, right ? kRightElbow : kLeftElbow);
            if (wrist.y > elbow.y && wrist.y > chest.y)
                swings.add(glm::dot(flat(wrist - neck), left));
            else
                swings.reset();
            if (glm::length(flat(wrist - shoulder)) >= kReachMetres && wrist.y > pelvis.y &&
                wrist.y < head.y)
                (right ? reachRight : reachLeft) += 1;

            // Punch: a rising crossing of the reach line, fast, at chest to head height.
            const float reach = glm::dot(flat(wrist - chest), fwd);
            if (reach < kPunchRearm) punchArmed[side] = true;
            if (f > 0 && punchArmed[side] && reach >= kPunchReach && wrist.y > chest.y - 0.3f &&
                wrist.y < head.y + 0.15f) {
                float fastest = 0;
                for (int g = std::max(1, f - 4); g <= f; ++g) {
                    const int joint = right ? kRightWrist : kLeftWrist;
                    const float a = glm::dot(flat(clip.at(g - 1, joint) - clip.at(g - 1, kSpine3)),
                                             facing[static_cast<size_t>(g - 1)]);
                    const float b = glm::dot(flat(clip.at(g, joint) - clip.at(g, kSpine3)),
                                             facing[static_cast<size_t>(g)]);
                    fastest = std::max(fastest, (b - a) * kFps);
                }
                // One fist: the other wrist is not on the same grip (a two-handed swing).
                const glm::vec3 other = clip.at(f, right ? kLeftWrist : kRightWrist);
                if (fastest >= kPunchSpeed && glm::length(other - wrist) > kSlashHandsApart) {
                    ++m.punches;
                    punchArmed[side] = false;
                }
            }

            // Kick: the foot high in front of the pelvis while the other one stands.
            const glm::vec3 ankle = clip.at(f, right ? kRightAnkle : kLeftAnkle);
            if (glm::dot(flat(ankle - pelvis), fwd) >= kKickForward &&
                footLow(f, !right) < kKickOtherFootLow)
                m.kickHeight = std::max(m.kickHeight, ankle.y - floor);
        }

        const glm::vec3 up = head - pelvis;
        const float degrees = std::atan2(glm::dot(flat(up), fwd), up.y) * kDegrees;
        // Lean counted only with the arms down (a bow) or up (a call), -90 otherwise.
        leanDown[static_cast<size_t>(f)] = armsDown ? degrees : -90.0f;
        leanUp[static_cast<size_t>(f)] = armsUp ? degrees : -90.0f;

        if (f > 0) {
            for (int joint : {kLeftWrist, kRightWrist})
                wristSpeed += glm::length((clip.at(f, joint) - pelvis) -
                                          (clip.at(f - 1, joint) - clip.at(f - 1, kPelvis)));
            for (int joint : {kLeftAnkle, kRightAnkle})
                ankleSpeed += glm::length((clip.at(f, joint) - pelvis) -
                                          (clip.at(f - 1, joint) - clip.at(f - 1, kPelvis)));
        }
    }
    const float frames = static_cast<float>(n);
    m.flight = static_cast<float>(flight) / frames;
    m.aboveHeadRight = static_cast<float>(headRight) / frames;
    m.aboveHeadLeft = static_cast<float>(headLeft) / frames;
    m.aboveHeadBoth = static_cast<float>(headBoth) / frames;
    m.swingsRight = swingRight.swings();
    m.swingsLeft = swingLeft.swings();
    m.reachRight = static_cast<float>(reachRight) / frames;
    m.reachLeft = static_cast<float>(reachLeft) / frames;
    // Per frame pair, two limbs each, in m/s.
    m.wristActivity = wristSpeed * kFps / (2.0f * (frames - 1.0f));
    m.ankleActivity = ankleSpeed * kFps / (2.0f * (frames - 1.0f));

    // Lean held for a quarter second: the largest minimum over a sliding window.
    const int hold = std::min(n, kLeanHoldFrames);
    m.leanArmsDown = m.leanArmsUp = -90.0f;
    for (int f = 0; f + hold <= n; ++f) {
        m.leanArmsDown = std::max(
            m.leanArmsDown, *std::min_element(leanDown.begin() + f, leanDown.begin() + f + hold));
        m.leanArmsUp = std::max(m.leanArmsUp,
                                *std::min_element(leanUp.begin() + f, leanUp.begin() + f + hold));
    }

    // Slash: both hands up together, then down by half a metre within half a second.
    for (int f = 0; f < n; ++f) {
        const glm::vec3 l = clip.at(f, kLeftWrist), r = clip.at(f, kRightWrist);
        const float top = clip.at(f, kHead).y;
        if (!(l.y > top && r.y > top && glm::length(l - r) < kSlashHandsApart)) continue;
        const float height = 0.5f * (l.y + r.y);
        for (int g = f + 1; g < std::min(n, f + 1 + kSlashFrames); ++g) {
            if (0.5f * (clip.at(g, kLeftWrist).y + clip.at(g, kRightWrist).y) <=
                height - kSlashDrop) {
                ++m.slashes;
                f = g;
                break;
            }
        }
    }
    return m;
}

std::vector<std::pair<std::string, float>> measureColumns(const ContentMeasures& m) {
    return {{"seconds", m.seconds},
            {"forward", m.forward},
            {"lateral", m.lateral},
            {"path", m.path},
            {"speed", m.speed},
            {"straightness", m.straightness},
            {"turn_degrees", m.turnDegrees},
            {"flight", m.flight},
            {"above_head_right", m.aboveHeadRight},
            {"above_head_left", m.aboveHeadLeft},
            {"above_head_both", m.aboveHeadBoth},
            {"swings_right", static_cast<float>(m.swingsRight)},
            {"swings_left", static_cast<float>(m.swingsLeft)},
            {"reach_right", m.reachRight},
            {"reach_left", m.reachLeft},
            {"punches", static_cast<float>(m.punches)},
            {"kick_height", m.kickHeight},
            {"slashes", static_cast<float>(m.slashes)},
            {"lean_arms_down", m.leanArmsDown},
            {"lean_arms_up", m.leanArmsUp},
            {"wrist_activity", m.wristActivity},
            {"ankle_activity", m.ankleActivity}};
}

}  // namespace come::eval
