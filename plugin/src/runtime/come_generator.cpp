// come::Generator on a model directory: request validation, batching, and clips out.
#include <algorithm>
#include <stdexcept>

#include "come/skeleton/features.hpp"
#include "come/skeleton/foot_pinning.hpp"
#include "diffusion/cancelled.hpp"
#include "runtime/compute_device.hpp"
#include "runtime/generator.hpp"
#include "runtime/job.hpp"
#include "runtime/latent_generation.hpp"
#include "runtime/model_directory.hpp"
#include "runtime/motion_composition.hpp"
#include "runtime/request_validation.hpp"
#include "runtime/start_heading.hpp"
#include "tensor/feature_tensors.hpp"

namespace come {

namespace {

// Row blocks of targets stacked into one batch (every block has the same fields).
JointTargets concatenateRows(const std::vector<JointTargets>& blocks) {
    const auto stack = [&](torch::Tensor JointTargets::*field) {
        std::vector<torch::Tensor> rows;
        for (const JointTargets& b : blocks)
            if ((b.*field).defined()) rows.push_back(b.*field);
        return rows.empty() ? torch::Tensor() : torch::cat(rows).contiguous();
    };
    return {stack(&JointTargets::positions), stack(&JointTargets::weights),
            stack(&JointTargets::bodyPositions), stack(&JointTargets::bodyWeights)};
}

class ComeGenerator final : public Generator {
  public:
    explicit ComeGenerator(LoadedModel model) : model_(std::move(model)) {}

    std::vector<GeneratedClip> generate(const GenerationRequest& request,
                                        const StepCallback& onStep) const override {
        validateRequest(request, *this);
        c10::InferenceMode inference;
        const int frames = framesFor(request.seconds);

        LatentBatchRequest batch;
        for (const auto& prompt : request.prompts)
            for (int s = 0; s < request.samplesPerPrompt; ++s) {
                batch.prompts.push_back(prompt);
                batch.frames.push_back(frames);
            }
        batch.cfgScale = request.cfgScale;
        batch.steps = request.steps;
        batch.sampler = request.sampler;
        batch.seed = request.seed;
        batch.controlScale = request.controlScale;
        // Each prompt is generated in its clip's own frame, the request turned into it.
        const std::vector<float> headings = startHeadings(model_, request, frames);
        const int64_t n = static_cast<int64_t>(batch.prompts.size());
        const int64_t samples = request.samplesPerPrompt;
        if (request.trajectory) {
            std::vector<torch::Tensor> positions;
            for (float heading : headings)
                positions.push_back(
                    trajectoryTensors(turnedBy(*request.trajectory, -heading), frames)
                        .positions.expand({samples, -1, -1}));
            const TrajectoryTensors t = trajectoryTensors(*request.trajectory, frames);
            batch.controlPositions = torch::cat(positions).contiguous();
            batch.controlMask = t.constrained.expand({n, -1}).contiguous();
            const torch::Tensor fit = request.fitTrajectory ? t.exact : torch::zeros_like(t.exact);
            batch.fitMask = fit.expand({n, -1}).contiguous();
            batch.targets = pelvisTargets(batch.controlPositions, batch.controlMask);
        }
        if (!request.targets.empty()) {
            std::vector<JointTargets> perPrompt;
            for (float heading : headings)
                perPrompt.push_back(
                    jointTargets(turnedBy(request.targets, -heading), samples, frames));
            batch.targets = mergeTargets(batch.targets, concatenateRows(perPrompt));
        }
        batch.guidance.strength = request.guidance;

        const LatentBatchResult result = generateBatch(
            model_, batch, onStep ? diffusion::StepCallback(onStep) : diffusion::StepCallback());

        std::vector<GeneratedClip> clips;
        for (int64_t i = 0; i < static_cast<int64_t>(batch.prompts.size()); ++i) {
            GeneratedClip clip;
            clip.prompt = batch.prompts[static_cast<size_t>(i)];
            clip.sample = static_cast<int>(i % request.samplesPerPrompt);
            clip.features = featureClipOf(result.features, i, frames);
            if (request.pinFeet) clip.features = pinPlantedFeet(clip.features);
            clip.heading = headings[static_cast<size_t>(i / samples)];
            clip.joints = turnedBy(jointsFromFeatures(clip.features), clip.heading);
            clip.unknownWords = result.unknownWords[static_cast<size_t>(i)];
            clips.push_back(std::move(clip));
        }
        return clips;
    }

    GeneratedClip compose(const CompositionRequest& request,
                          const StepCallback& onStep) const override {
        validateComposition(request, limits_);
        validateSampler(request.sampler, request.steps, *this);
        c10::InferenceMode inference;
        CompositionRequest own = request;  // in the clip's own frame
        if (own.trajectory) own.trajectory = turnedBy(*own.trajectory, -request.heading);
        own.targets = turnedBy(own.targets, -request.heading);
        ComposedMotion composed = composeMotion(
            model_, own, onStep ? diffusion::StepCallback(onStep) : diffusion::StepCallback());
        GeneratedClip clip;
        for (const TimelineSegment& segment : request.segments)
            clip.prompt += (clip.prompt.empty() ? "" : " | ") + segment.prompt;
        clip.features = std::move(composed.features);
        // Kept frames come out exactly: only timelines are pinned.
        if (request.pinFeet && request.keep.empty()) clip.features = pinPlantedFeet(clip.features);
        clip.heading = wrapHeading(request.heading);
        clip.joints = turnedBy(jointsFromFeatures(clip.features), clip.heading);
        for (auto& words : composed.unknownWords)
            for (auto& word : words)
                if (std::find(clip.unknownWords.begin(), clip.unknownWords.end(), word) ==
                    clip.unknownWords.end())
                    clip.unknownWords.push_back(std::move(word));
        clip.transitions = std::move(composed.transitions);
        return clip;
    }

    std::vector<std::string> unknownWords(const std::string& prompt) const override {
        requirePromptFits(prompt);
        c10::InferenceMode inference;
        return model_.textEncoder->encode({prompt}).unknownWords.at(0);
    }

    PromptFamiliarity familiarity(const std::string& prompt, size_t count) const override {
        requirePromptFits(prompt);
        if (!model_.captionIndex) return {};
        return model_.captionIndex->familiarity(*model_.textEncoder, prompt, count);
    }

    bool hasControlNet() const override { return static_cast<bool>(model_.controlnet); }
    std::optional<StudentInfo> student() const override {
        const auto& spec = model_.manifest.student;
        if (!spec) return std::nullopt;
        StudentInfo info;
        info.defaultSteps = spec->defaultSteps;
        info.maxSteps = spec->gridPoints(model_.manifest.schedule.numTrainTimesteps);
        info.guidanceMin = static_cast<float>(spec->guidanceMin);
        info.guidanceMax = static_cast<float>(spec->guidanceMax);
        return info;
    }
    int framesFor(float seconds) const override {
        return framesForSeconds(seconds, int64_t(1)
                                             << model_.manifest.config.mocmae.downsampleLayers);
    }
    std::vector<std::string> examplePrompts() const override {
        return model_.manifest.examplePrompts;
    }
    std::string name() const override { return model_.manifest.name; }
    std::string description() const override { return model_.manifest.description; }
    const GeneratorLimits& limits() const override { return limits_; }
    std::string device() const override { return deviceName(model_.placement.device); }
    std::string precision() const override { return precisionName(model_.placement.dtype); }

  private:
    void requirePromptFits(const std::string& prompt) const {
        if (prompt.size() > limits_.maxPromptBytes)
            throw std::invalid_argument("prompt is longer than " +
                                        std::to_string(limits_.maxPromptBytes) + " bytes");
    }

    LoadedModel model_;
    GeneratorLimits limits_;
};

}  // namespace

std::shared_ptr<const Generator> Generator::load(const std::filesystem::path& modelDir,
                                                 const LoadProgress& progress,
                                                 const ComputeOptions& compute) {
    const ComputePlacement placement = resolveCompute(compute);  // before any file is read
    // No gradients, but not InferenceMode: constraint guidance differentiates through the
    // decoder, and weights made under InferenceMode may not be saved for backward.
    torch::NoGradGuard noGradients;
    return std::make_shared<ComeGenerator>(loadModelDirectory(modelDir, progress, placement));
}

}  // namespace come
