#include "come/skeleton/foot_hold.hpp"

#include <algorithm>
#include <cmath>

namespace come {
namespace {

float smooth(float x) {
    x = std::clamp(x, 0.0f, 1.0f);
    return x * x * (3.0f - 2.0f * x);
}

}  // namespace

FootHold footHold(const std::vector<glm::vec3>& positions, const std::vector<bool>& planted,
                  float leash, int blendFrames, int minContactFrames, HoldPoint point) {
    const int n = static_cast<int>(std::min(positions.size(), planted.size()));
    FootHold out{std::vector<float>(positions.size(), 0.0f),
                 std::vector<glm::vec3>(positions.size(), glm::vec3(0.0f))};
    std::vector<glm::vec3> mixed(positions.size(), glm::vec3(0.0f));
    std::vector<float> mixedWeight(positions.size(), 0.0f);
    for (int f = 0; f < n;) {
        if (!planted[f]) {
            ++f;
            continue;
        }
        int end = f;
        while (end < n && planted[end]) ++end;
        if (end - f >= minContactFrames) {
            std::vector<glm::vec3> hold(end - f);
            if (point == HoldPoint::kLanding) {
                glm::vec3 at = positions[f];
                for (int k = f; k < end; ++k) {
                    const glm::vec3 d = positions[k] - at;
                    const float len = glm::length(d);
                    if (len > leash) at += d * (1.0f - leash / len);
                    hold[k - f] = at;
                }
            } else {
                glm::vec3 centre(0.0f);
                for (int k = f; k < end; ++k) centre += positions[k];
                centre /= float(end - f);
                for (int k = f; k < end; ++k) {
                    const glm::vec3 d = centre - positions[k];
                    const float len = glm::length(d);
                    hold[k - f] = len > leash ? positions[k] + d * (leash / len) : centre;
                }
            }
            const int b = std::max(0, blendFrames);
            for (int k = std::max(0, f - b); k < std::min(n, end + b); ++k) {
                float w = 1.0f;
                const glm::vec3 target =
                    k < f ? hold.front() : (k >= end ? hold.back() : hold[k - f]);
                if (k < f) w = smooth(1.0f - static_cast<float>(f - k) / (b + 1));
                if (k >= end) w = smooth(1.0f - static_cast<float>(k - end + 1) / (b + 1));
                // Where two runs' blends overlap (a short lift between contacts): a landing hold
                // keeps the stronger run's point (a planted foot never moves towards the next
                // contact); centre holds, which sit away from where the foot lands and lifts,
                // are mixed by weight so the foot travels between them instead of jumping.
                // Inside a run its own hold alone counts.
                const bool own = k >= f && k < end;
                if (planted[k] && !own) continue;
                if (point == HoldPoint::kLanding) {
                    if (w > out.weight[k]) {
                        out.weight[k] = w;
                        mixed[k] = target;
                        mixedWeight[k] = 1.0f;
                    }
                    continue;
                }
                out.weight[k] = std::max(out.weight[k], w);
                mixed[k] += w * target;
                mixedWeight[k] += w;
            }
        }
        f = end;
    }
    for (size_t k = 0; k < positions.size(); ++k)
        if (mixedWeight[k] > 0.0f) out.point[k] = mixed[k] / mixedWeight[k];
    return out;
}

TwoBoneSolution solveTwoBone(const glm::vec3& H, const glm::vec3& K, const glm::vec3& A,
                             const glm::vec3& target) {
    const float l1 = glm::distance(H, K), l2 = glm::distance(K, A);
    if (!(l1 > 1e-9f && l2 > 1e-9f)) return {K, A, false};
    const glm::vec3 toT = target - H;
    const float dist = glm::length(toT);
    if (!(dist > 1e-9f)) return {K, A, false};
    const float reach =
        std::clamp(dist, std::fabs(l1 - l2) + 1e-4f * (l1 + l2), (l1 + l2) * 0.9999f);
    const glm::vec3 dir = toT / dist;
    glm::vec3 bend = (K - H) - glm::dot(K - H, dir) * dir;
    if (glm::length(bend) < 1e-6f * l1) bend = glm::cross(dir, glm::vec3(1, 0, 0));
    bend = glm::normalize(bend);
    const float cosA =
        std::clamp((l1 * l1 + reach * reach - l2 * l2) / (2 * l1 * reach), -1.0f, 1.0f);
    return {H + l1 * (cosA * dir + std::sqrt(1 - cosA * cosA) * bend), H + dir * reach, true};
}

}  // namespace come
