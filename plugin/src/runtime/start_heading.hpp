#pragma once
// The way a generated clip faces at its start. Features describe a clip in its own frame (frame
// 0's pelvis over the origin, facing +Z: HumanML3D cannot say otherwise), so a clip asked to
// follow a path that leaves the origin in another direction had to turn or walk crabwise first,
// and its feet slid. Generation instead turns the request into the clip's frame by a start
// heading (a yaw about +Y through the origin), generates there, and turns the joints back: the
// path is met as given, the body starting along it. With kAuto the heading is the path's
// direction at its start less the direction the prompt's own motion takes (so "walks backwards"
// on a path going -Z still starts facing +Z).
#include <glm/glm.hpp>

#include <optional>
#include <string>
#include <vector>

#include "come/skeleton/heading.hpp"
#include "come/skeleton/joint_targets.hpp"
#include "runtime/generator.hpp"
#include "runtime/model_directory.hpp"

namespace come {

// Turned by `heading` about +Y through the origin (come/skeleton/heading).
PelvisTrajectory turnedBy(PelvisTrajectory trajectory, float heading);
// World-space targets are turned; body-space ones are the body's own and stay as they are.
std::vector<JointTarget> turnedBy(std::vector<JointTarget> targets, float heading);

// Where the requested pelvis first leaves the start: the earliest constrained frame (of the
// trajectory, or a world-space pelvis target) at least kPathStartDistance from the origin over
// the ground, within `frames`.
inline constexpr float kPathStartDistance = 0.5f;
struct PathStart {
    int frame = 0;
    glm::vec2 ground{0.0f};  // x, z
};
std::optional<PathStart> pathStart(const std::optional<PelvisTrajectory>& trajectory,
                                   const std::vector<JointTarget>& targets, int frames);

// The heading that lines a motion up with the path: the path's direction at `start` less the
// way the prompt's own motion goes, `naturalPelvis` (its unconstrained pelvis over the ground at
// that frame) to the nearest quarter turn: forward, left, right or back (+Z when it has moved
// less than kNaturalTravel: a motion that stays in place faces the path). Quarter turns, because
// what matters is whether the prompt walks forwards, sideways or backwards, not a sample's drift.
inline constexpr float kNaturalTravel = 0.25f;
float alignedHeading(const PathStart& start, glm::vec2 naturalPelvis);

// The start heading of every prompt of `request` (kFixed: the request's; kAuto: 0 unless the
// request asks the pelvis away from the start, then alignedHeading on the prompt's own motion,
// sampled once without control at a few steps: kNaturalSteps of DPM-Solver++, or the student's
// steps when the request samples with it).
inline constexpr int kNaturalSteps = 4;
std::vector<float> startHeadings(const LoadedModel& model, const GenerationRequest& request,
                                 int frames);

}  // namespace come
