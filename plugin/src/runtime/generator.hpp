#pragma once
// come::Generator: the C++ API of generation. Loads a model directory once (configuration,
// weights, text encoder, Mean/Std, optional ControlNet) and generates clips from prompts. A loaded
// Generator is immutable and safe to share between threads; every call owns its own state
// (random generator, buffers), so the same request and seed always give the same clip.
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "come/skeleton/humanml3d.hpp"
#include "come/skeleton/joint_targets.hpp"
#include "runtime/compute_options.hpp"
#include "runtime/prompt_familiarity.hpp"

namespace come {

// The samplers, in the order of the C ABI's COME_SAMPLER_* values and the viewer's list.
// kLcm: the model's consistency-distilled student (1 to a few steps; models without one refuse
// it).
enum class SamplerChoice { kDpmppSde, kDpmppOde, kDdim, kDdpm, kLcm };
inline constexpr std::array<SamplerChoice, 5> kSamplerChoices = {
    SamplerChoice::kDpmppSde, SamplerChoice::kDpmppOde, SamplerChoice::kDdim, SamplerChoice::kDdpm,
    SamplerChoice::kLcm};
// "dpmpp-sde", "dpmpp-ode", "ddim", "ddpm", "lcm" (throws std::invalid_argument listing them).
SamplerChoice parseSamplerChoice(const std::string& name);
std::string samplerChoiceName(SamplerChoice choice);
// kSamplerChoices[index]; throws std::invalid_argument for any other index.
SamplerChoice samplerChoiceAt(int index);
// What generation uses unless told otherwise: DPM-Solver++ 2M (ODE). The paper's default is the
// SDE variant; on the shipped model the sampler study measured ODE at 10 steps clearly ahead
// (R-precision top-3 0.927 vs 0.838 on the test split, FID 0.080 vs 0.092).
inline constexpr SamplerChoice kDefaultSampler = SamplerChoice::kDpmppOde;

// A pelvis trajectory at 20 fps in the clip's global frame (metres). `mask[i] != 0` marks frame i
// as constrained; the values of unconstrained frames are ignored (zero is a valid position).
// Every constrained frame steers the ControlNet; kTrajectoryExact frames are also met exactly in
// x and z when the request fits the trajectory (the root path fit after decoding: heights stay
// the motion's own), kTrajectoryGuide frames never are.
inline constexpr uint8_t kTrajectoryExact = 1;
inline constexpr uint8_t kTrajectoryGuide = 2;
struct PelvisTrajectory {
    std::vector<glm::vec3> positions;
    std::vector<uint8_t> mask;
};

// Which way a clip faces at its start (runtime/start_heading).
enum class HeadingChoice {
    kAuto,   // along a drawn trajectory's start, lined up with the prompt's own direction of
             // travel (+Z for scattered keyframes and without a trajectory)
    kFixed,  // GenerationRequest::heading
};

struct GenerationRequest {
    std::vector<std::string> prompts;  // one clip per prompt and sample
    float seconds = 6.0f;              // clip length, kMinFrames..kMaxFrames at 20 fps
    float cfgScale = 2.5f;
    int steps = 10;
    SamplerChoice sampler = kDefaultSampler;
    uint64_t seed = 0;
    int samplesPerPrompt = 1;
    std::optional<PelvisTrajectory> trajectory;  // needs a model with a ControlNet
    float controlScale = 1.0f;
    // With a trajectory: after decoding, move the root over the ground so the pelvis passes
    // exactly through the kTrajectoryExact frames in x and z (false: the ControlNet's own path,
    // which drifts by decimetres).
    bool fitTrajectory = true;
    // End-effector, waypoint and pose targets (come/skeleton/joint_targets), frames within the
    // clip; any model takes them.
    std::vector<JointTarget> targets;
    // Sampling-time guidance towards the trajectory and the targets: the clean motion each step
    // predicts is decoded and moved down its distance to them (0 off, 1 the full step, <= 2).
    float guidance = 1.0f;
    // Planted feet (the clip's foot contacts) held in place with two-bone IK, blended in and out,
    // after guidance and the fit (skeleton/foot_pinning).
    bool pinFeet = true;
    // The start heading: the request is turned into the clip's own frame (features face +Z at
    // frame 0), generated there and the joints turned back, so the body starts along the path.
    HeadingChoice headingChoice = HeadingChoice::kAuto;
    float heading = 0.0f;  // kFixed: radians about +Y, 0 faces +Z, pi/2 faces +X
};

struct GeneratedClip {
    std::string prompt;    // a composition's: its segments' prompts joined by " | "
    int sample = 0;        // index among the prompt's samples
    FeatureClip features;  // real (denormalised) 263-dim features, 20 fps
    JointClip joints;      // recovered joint positions, metres, turned by `heading`
    // The start heading (radians about +Y through the origin): `features` are in the clip's own
    // frame (facing +Z at frame 0), `joints` are jointsFromFeatures(features) turned by it.
    float heading = 0.0f;
    std::vector<std::string> unknownWords;
    std::vector<int> transitions;  // a composition's: the frames where a segment starts
};

struct CompositionRequest;  // runtime/composition_request.hpp

// Called after each diffusion step; return false to cancel (generate then throws come::Cancelled).
using StepCallback = std::function<bool(int step, int steps)>;
// Called after each part of a model is loaded (done of total); return false to abort the load
// (it then throws come::Cancelled).
using LoadProgress = std::function<bool(int done, int total)>;

struct GeneratorLimits {
    size_t maxPromptBytes = 64 * 1024;  // longer prompts are refused (not truncated silently)
    int maxBatch = 64;                  // prompts x samples per call
};

// The consistency-distilled student a model may ship (sampler kLcm): its default and largest
// step counts and the guidance scales it was distilled on (others are extrapolated).
struct StudentInfo {
    int defaultSteps = 2;
    int maxSteps = 10;
    float guidanceMin = 1.0f, guidanceMax = 5.0f;
};

class Generator {
  public:
    virtual ~Generator() = default;
    // Loads `modelDir` onto `compute`'s device and precision; throws std::runtime_error naming
    // the file and the first mismatch, std::invalid_argument for a device or precision this
    // build or machine cannot run.
    static std::shared_ptr<const Generator> load(const std::filesystem::path& modelDir,
                                                 const LoadProgress& progress = {},
                                                 const ComputeOptions& compute = {});

    // Validates the request (validateRequest) before any work, then generates.
    virtual std::vector<GeneratedClip> generate(const GenerationRequest& request,
                                                const StepCallback& onStep = {}) const = 0;
    // A timeline, a continuation, an in-between or a span redone (runtime/composition_request):
    // validated (validateComposition), then sampled in one pass (runtime/motion_composition).
    virtual GeneratedClip compose(const CompositionRequest& request,
                                  const StepCallback& onStep = {}) const = 0;
    virtual std::vector<std::string> unknownWords(const std::string& prompt) const = 0;
    // The `count` training captions nearest to `prompt` and whether it is like any of them
    // (nothing is listed for models packaged without training_captions.json). The first call
    // embeds the model's captions once.
    virtual PromptFamiliarity familiarity(const std::string& prompt, size_t count = 3) const = 0;
    virtual bool hasControlNet() const = 0;
    virtual std::optional<StudentInfo> student() const = 0;
    // Frames a request of `seconds` produces (whole latent steps within 40..196).
    virtual int framesFor(float seconds) const = 0;
    // A few prompts the model knows well (for UIs), from its model card.
    virtual std::vector<std::string> examplePrompts() const = 0;
    // The manifest's name and one-line description.
    virtual std::string name() const = 0;
    virtual std::string description() const = 0;
    virtual const GeneratorLimits& limits() const = 0;
    // Where it runs: "cpu", "cuda:0", ...; "float32", "float16" or "bfloat16".
    virtual std::string device() const = 0;
    virtual std::string precision() const = 0;
};

}  // namespace come
