#pragma once
// The pelvis path an animator draws on the ground (a dragged stroke) or places as keyframes
// (a point with a time each), and its conversion into the ControlNet's per-frame constraint.
#include <optional>
#include <vector>

#include <glm/vec3.hpp>

#include "runtime/generator.hpp"

namespace come::viewer {

class TrajectoryTool {
  public:
    enum class Mode { kStroke, kKeyframes };
    struct Point {
        glm::vec3 position;  // on the ground (y = 0)
        float time = 0.0f;   // seconds; keyframes only (a stroke spreads over the clip)
    };

    Mode mode = Mode::kStroke;
    static constexpr size_t kMaxPoints = 4096;
    static constexpr float kPelvisHeight = 0.93f;  // HumanML3D's standing pelvis height

    const std::vector<Point>& points() const { return points_; }
    bool empty() const { return points_.empty(); }
    void clear() { points_.clear(); }
    // Stroke: appends when the point is at least 5 cm from the last one; a stroke begun away
    // from the origin starts there first (the clip's first frame is at the origin, so the path
    // leads from the character to the stroke). Keyframes: adds or replaces the keyframe at
    // `time`. Points past kMaxPoints are ignored.
    void addPoint(const glm::vec3& ground, float time);
    void removeLast();
    // Moves the point nearest to `ground` (within `radius`) there; false when none is near.
    bool movePointNear(const glm::vec3& ground, float radius);

    // Per-frame constraint for `frames` frames at 20 fps: a stroke is spread along its arc
    // length over the whole clip (every frame constrained); keyframes constrain their frames.
    // nullopt when there is nothing to constrain.
    std::optional<PelvisTrajectory> constraint(int frames) const;

  private:
    std::vector<Point> points_;
};

}  // namespace come::viewer
