#include "trajectory_tool.hpp"

#include <algorithm>
#include <cmath>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "come/skeleton/humanml3d.hpp"

namespace come::viewer {

void TrajectoryTool::addPoint(const glm::vec3& ground, float time) {
    if (!std::isfinite(ground.x) || !std::isfinite(ground.z) || !std::isfinite(time)) return;
    const Point p{glm::vec3(ground.x, 0.0f, ground.z), std::max(time, 0.0f)};
    if (mode == Mode::kKeyframes) {
        for (auto& q : points_)
            if (std::abs(q.time - p.time) < 0.5f / kFps) {
                q = p;
                return;
            }
        if (points_.size() >= kMaxPoints) return;
        points_.push_back(p);
        std::sort(points_.begin(), points_.end(),
                  [](const Point& a, const Point& b) { return a.time < b.time; });
        return;
    }
    if (points_.size() >= kMaxPoints) return;
    if (points_.empty() && glm::length(p.position) >= 0.05f)
        points_.push_back(Point{glm::vec3(0.0f), 0.0f});
    if (!points_.empty() && glm::length(points_.back().position - p.position) < 0.05f) return;
    points_.push_back(p);
}

void TrajectoryTool::removeLast() {
    if (!points_.empty()) points_.pop_back();
}

bool TrajectoryTool::movePointNear(const glm::vec3& ground, float radius) {
    Point* best = nullptr;
    float bestDistance = radius;
    for (auto& p : points_) {
        const float d = glm::length(glm::vec3(ground.x, 0, ground.z) - p.position);
        if (d <= bestDistance) bestDistance = d, best = &p;
    }
    if (!best) return false;
    best->position = glm::vec3(ground.x, 0.0f, ground.z);
    return true;
}

std::optional<PelvisTrajectory> TrajectoryTool::constraint(int frames) const {
    if (points_.empty() || frames < 1) return std::nullopt;
    PelvisTrajectory t;
    t.positions.assign(size_t(frames), glm::vec3(0.0f));
    t.mask.assign(size_t(frames), 0);
    const auto lift = [](glm::vec3 p) { return glm::vec3(p.x, kPelvisHeight, p.z); };
    if (mode == Mode::kKeyframes) {
        for (const auto& p : points_) {
            const int f = int(std::lround(p.time * kFps));
            if (f < 0 || f >= frames) continue;
            t.positions[size_t(f)] = lift(p.position);
            t.mask[size_t(f)] = 1;
        }
        if (std::none_of(t.mask.begin(), t.mask.end(), [](uint8_t m) { return m != 0; }))
            return std::nullopt;
        return t;
    }
    // Cumulative arc length, then a uniform walk along it: constant speed over the clip.
    std::vector<float> along(points_.size(), 0.0f);
    for (size_t i = 1; i < points_.size(); ++i)
        along[i] = along[i - 1] + glm::length(points_[i].position - points_[i - 1].position);
    const float total = along.back();
    for (int f = 0; f < frames; ++f) {
        const float s = frames > 1 ? total * float(f) / float(frames - 1) : 0.0f;
        size_t i = 1;
        while (i < points_.size() && along[i] < s) ++i;
        glm::vec3 p = points_.front().position;
        if (i < points_.size()) {
            const float span = along[i] - along[i - 1];
            const float u = span > 0.0f ? (s - along[i - 1]) / span : 0.0f;
            p = glm::mix(points_[i - 1].position, points_[i].position, u);
        } else {
            p = points_.back().position;
        }
        t.positions[size_t(f)] = lift(p);
        t.mask[size_t(f)] = 1;
    }
    return t;
}

}  // namespace come::viewer
