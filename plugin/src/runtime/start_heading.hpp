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
#include "runtime/latent_generation.hpp"
#include "runtime/model_directory.hpp"

namespace come {

// Turned by `heading` about +Y through the origin (come/skeleton/heading).
PelvisTrajectory turnedBy(PelvisTrajectory trajectory, float heading);
// World-space targets are turned; body-space ones are the body's own and stay as they are.
std::vector<JointTarget> turnedBy(std::vector<JointTarget> targets, float heading);

// Where a drawn path first leaves the start: the earliest constrained frame of the trajectory at
// least kPathStartDistance from the origin over the ground, within `frames` and the first
// kPathStartFrames, with at least half of the frames up to it constrained. Only a path that
// says where the clip starts going sets its heading: scattered keyframes and end points leave
// the clip facing +Z and the motion turns towards them (on the test split, turning clips
// towards their sparse keyframes or end points raised FID and skating).
inline constexpr float kPathStartDistance = 1.0f;
inline constexpr int kPathStartFrames = 40;  // 2 s
struct PathStart {
    int frame = 0;
    glm::vec2 ground{0.0f};  // x, z
};
std::optional<PathStart> pathStart(const std::optional<PelvisTrajectory>& trajectory, int frames);

// The heading that lines a motion up with the path: the path's direction at `start` less the
// direction of `naturalPelvis`, the prompt's own unconstrained pelvis over the ground at that
// frame, so that the motion the prompt makes by itself passes through the path's start (a walk
// then faces along the path, a backwards walk turns its back to it, a turning walk starts turned
// less). A motion that has moved less than kNaturalTravel by then faces the path.
inline constexpr float kNaturalTravel = 0.25f;
float alignedHeading(const PathStart& start, glm::vec2 naturalPelvis);

// Each row's own pelvis over the ground at frame at[i]: `batch` (its prompts, lengths, CFG,
// seed and sampler) sampled without control or targets at a few steps, kNaturalSteps of
// DPM-Solver++ (or the student's steps when `batch` samples with it): enough for the way a
// prompt moves.
inline constexpr int kNaturalSteps = 4;
std::vector<glm::vec2> naturalPelvis(const LoadedModel& model, LatentBatchRequest batch,
                                     const std::vector<int>& at);

// The start heading of every prompt of `request` (kFixed: the request's; kAuto: 0 unless its
// trajectory has a pathStart, then alignedHeading on the prompt's own motion).
std::vector<float> startHeadings(const LoadedModel& model, const GenerationRequest& request,
                                 int frames);

}  // namespace come
