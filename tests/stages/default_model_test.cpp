// The embedded default model as a user meets it: it loads from assets/models/default, knows its
// example prompts, generates a full-length clip of plausible human motion deterministically by
// seed, reports unknown words, its ControlNet acts on the clip, and the shipped evaluator
// recognises what it generates.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>

#include "come/skeleton/captions.hpp"
#include "come/skeleton/features.hpp"
#include "eval/evaluator.hpp"
#include "runtime/generator.hpp"
#include "support/shared_dir.hpp"

namespace fs = std::filesystem;
using namespace come;

namespace {

fs::path modelDir() {
    return test::sourceDir() / "assets/models/default";
}

double pelvisError(const GeneratedClip& clip, const PelvisTrajectory& path) {
    double sum = 0.0;
    int n = 0;
    for (int t = 0; t < clip.joints.frames; ++t)
        if (path.mask[size_t(t)]) {
            sum += glm::length(clip.joints.at(t, 0) - path.positions[size_t(t)]);
            ++n;
        }
    return sum / std::max(n, 1);
}

}  // namespace

class DefaultModel : public ::testing::Test {
  protected:
    void SetUp() override {
        if (!fs::exists(modelDir() / "model.json"))
            GTEST_SKIP() << modelDir().string() << " not found (no shipped model); skipping";
        if (!generator_) generator_ = Generator::load(modelDir());
    }
    static std::shared_ptr<const Generator> generator_;
};
std::shared_ptr<const Generator> DefaultModel::generator_;

TEST_F(DefaultModel, GeneratesPlausibleFullLengthClips) {
    const auto examples = generator_->examplePrompts();
    ASSERT_GE(examples.size(), 3u);
    GenerationRequest request;
    request.prompts = {examples[0]};
    request.seconds = 9.8f;
    request.seed = 4;
    const auto clips = generator_->generate(request);
    ASSERT_EQ(clips.size(), 1u);
    const auto& clip = clips[0];
    EXPECT_EQ(clip.features.frames, 196);
    EXPECT_TRUE(clip.unknownWords.empty());
    for (float v : clip.features.values) ASSERT_TRUE(std::isfinite(v));
    // A standing human: pelvis 0.45..1.35 m above the lowest foot, head above the pelvis.
    for (int t = 0; t < clip.joints.frames; t += 7) {
        const float foot = std::min(clip.joints.at(t, 10).y, clip.joints.at(t, 11).y);
        const float pelvis = clip.joints.at(t, 0).y - foot;
        EXPECT_GT(pelvis, 0.45f) << "frame " << t;
        EXPECT_LT(pelvis, 1.35f) << "frame " << t;
        EXPECT_GT(clip.joints.at(t, 15).y, clip.joints.at(t, 0).y) << "frame " << t;
    }
    // Same seed, same clip; another seed, another clip.
    EXPECT_EQ(generator_->generate(request)[0].features.values, clip.features.values);
    request.seed = 5;
    EXPECT_NE(generator_->generate(request)[0].features.values, clip.features.values);
}

TEST_F(DefaultModel, ReportsUnknownWords) {
    const auto unknown = generator_->unknownWords("a person plays the xylophone");
    ASSERT_FALSE(unknown.empty());
    EXPECT_EQ(unknown.back(), "xylophone");
}

// The shipped ControlNet acts on the clip, deterministically by seed, and with the root path fit
// (the default) the pelvis follows the path exactly. The ControlNet's own path does not reach it
// (the model card's Table 6: 0.42 m off on average with dense control, 0.54 m without, at this
// training budget), so that error is printed, not asserted; the stage test
// (tests/stages/stages_test.cpp) checks that ControlNet training lowers the pelvis error.
TEST_F(DefaultModel, ControlNetActsOnTheClipAndTheFitFollowsThePath) {
    ASSERT_TRUE(generator_->hasControlNet());
    // Walk 3 m forward (+Z) in 6 s at pelvis height 0.95 m.
    PelvisTrajectory path;
    const int frames = generator_->framesFor(6.0f);
    for (int t = 0; t < frames; ++t) {
        path.positions.emplace_back(0.0f, 0.95f, 3.0f * float(t) / float(frames - 1));
        path.mask.push_back(1);
    }
    GenerationRequest request;
    request.prompts = {"A person walks forward."};
    request.seconds = 6.0f;
    request.seed = 2;
    const auto plain = generator_->generate(request);
    request.trajectory = path;
    request.fitTrajectory = false;
    const auto controlled = generator_->generate(request);
    const auto again = generator_->generate(request);
    ASSERT_EQ(controlled[0].features.frames, frames);
    EXPECT_EQ(controlled[0].features.values, again[0].features.values);
    double change = 0.0;
    for (size_t i = 0; i < plain[0].features.values.size(); ++i) {
        ASSERT_TRUE(std::isfinite(controlled[0].features.values[i]));
        change = std::max<double>(
            change, std::abs(controlled[0].features.values[i] - plain[0].features.values[i]));
    }
    EXPECT_GT(change, 1e-3) << "the trajectory did not change the clip";
    request.fitTrajectory = true;
    const auto fitted = generator_->generate(request);
    for (int t = 0; t < frames; ++t) {  // on the path over the ground; heights are the motion's
        const glm::vec3 d = fitted[0].joints.at(t, 0) - path.positions[size_t(t)];
        ASSERT_LT(std::hypot(d.x, d.z), 1e-4) << "frame " << t;
    }
    std::printf(
        "pelvis error to a 3 m straight path: %.3f m without control, %.3f m with the "
        "ControlNet alone, %.3f m with the root path fit (height only)\n",
        pelvisError(plain[0], path), pelvisError(controlled[0], path),
        pelvisError(fitted[0], path));
}

// The shipped evaluator (assets/evaluator, trained on the training split only) judges the shipped
// model: a clip generated from a known prompt (fixed seed) lies nearer that prompt than the same
// style's caption of every other content in the caption table. (Not every content passes this
// for every seed: the model card's R-precision says how often.)
TEST_F(DefaultModel, ShippedEvaluatorRanksThePromptFirst) {
    const fs::path evaluatorDir = test::sourceDir() / "assets/evaluator";
    ASSERT_TRUE(fs::exists(evaluatorDir / "evaluator.json")) << evaluatorDir;
    eval::TrainedEvaluator evaluator = eval::TrainedEvaluator::load(evaluatorDir);
    const CaptionTable table = readCaptionTable(test::sourceDir() / "assets/captions/bandai.json");
    const std::string promptContent = "wave-right-hand";
    std::vector<DatasetText> candidates;  // [0]: the prompt
    for (const auto& entry : table.contents) {
        const std::string sentence = composeCaptions(table, entry.first, "normal")[0];
        DatasetText text;
        text.caption = sentence;
        std::stringstream tags(posTags(table, sentence));
        for (std::string t; tags >> t;) text.tokens.push_back(t);
        candidates.insert(entry.first == promptContent ? candidates.begin() : candidates.end(),
                          text);
    }
    ASSERT_EQ(candidates.size(), table.contents.size());
    ASSERT_EQ(candidates[0].caption,
              "A person waves the right hand above the head in a normal way.");

    GenerationRequest request;
    request.prompts = {candidates[0].caption};
    request.seconds = 6.0f;
    request.seed = 11;
    const GeneratedClip clip = generator_->generate(request).at(0);
    std::vector<const DatasetText*> texts;
    for (const auto& t : candidates) texts.push_back(&t);
    const torch::Tensor distances =
        (evaluator.embedTexts(texts) - evaluator.embedMotions({&clip.features})).norm(2, 1);
    const int64_t nearest = distances.argmin().item<int64_t>();
    EXPECT_EQ(nearest, 0) << "nearest caption: " << candidates[size_t(nearest)].caption;
    std::printf("prompt distance %.4f, nearest other caption %.4f\n", distances[0].item<double>(),
                distances.narrow(0, 1, distances.size(0) - 1).min().item<double>());
}
