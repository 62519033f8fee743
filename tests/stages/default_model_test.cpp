// The embedded default model as a user meets it: it loads from assets/models/default, knows its
// example prompts, generates a full-length clip of plausible human motion deterministically by
// seed, reports unknown words, offers example prompts it knows, its ControlNet acts on the clip,
// and the shipped evaluator
// recognises what it generates.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "come/skeleton/captions.hpp"
#include "come/skeleton/features.hpp"
#include "eval/evaluator.hpp"
#include "runtime/generator.hpp"
#include "support/bandai_contents.hpp"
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

// The example prompts the viewer and the README offer: worded as training captions are (the
// first ones are training captions, which find themselves first among the nearest).
TEST_F(DefaultModel, ExamplePromptsAreKnownToTheModel) {
    const auto examples = generator_->examplePrompts();
    ASSERT_GE(examples.size(), 6u);
    for (const auto& example : examples) {
        EXPECT_TRUE(generator_->unknownWords(example).empty()) << example;
        EXPECT_TRUE(generator_->familiarity(example, 1).familiar) << example;
    }
    const PromptFamiliarity own = generator_->familiarity(examples[0], 3);
    ASSERT_EQ(own.nearest.size(), 3u);
    EXPECT_EQ(own.nearest[0].caption, examples[0]);
    EXPECT_GT(own.nearest[0].similarity, 0.999f);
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
// model over every content of the caption table, in three styles (normal, dataset 2's elderly,
// dataset 1's happy) and four seeds: a clip generated from a content's caption should lie nearer
// that caption than the same style's caption of every other content (top 1 of 25; chance is 4%).
// Seed k uses each content's k-th sentence, for the prompt and the candidates alike.
// The model is only as good as its data: dataset 2's ten contents have about 40 takes per style
// and are recognised almost always, dataset 1's fifteen others at most one take per style, far less
// often (in a longer run of 600 clips, 8 seeds, every content came first at least once except
// dash). Measured here (LibTorch 1.13, this CPU) on these 300 clips: top 1 in 107 of 120 (0.89)
// for dataset 2's contents and 33 of 180 (0.18, four times chance) for the others; top 3 in 228
// of 300 (0.76). The bounds sit 6 to 9 points below, so that another LibTorch build's rounding
// may flip a dozen close calls (walk / walk-left / walk-right, bye / byebye); the model card's
// R-precision is the full measure.
namespace {

struct Tally {
    int clips = 0, top1 = 0, top3 = 0;
    double rate(int n) const { return double(n) / std::max(clips, 1); }
};
struct Ranking {
    Tally all, rich, sparse;  // every content; dataset 2's; dataset 1's others
};

// The shipped evaluator's rank of each prompt among one caption of each of the 25 contents,
// for 4 seeds x 3 styles of every content, sampled with `sampler` at `steps`.
Ranking rankPrompts(const Generator& generator, SamplerChoice sampler, int steps) {
    Ranking out;
    Tally &all = out.all, &rich = out.rich, &sparse = out.sparse;
    const fs::path evaluatorDir = test::sourceDir() / "assets/evaluator";
    EXPECT_TRUE(fs::exists(evaluatorDir / "evaluator.json")) << evaluatorDir;
    eval::TrainedEvaluator evaluator = eval::TrainedEvaluator::load(evaluatorDir);
    const CaptionTable table = readCaptionTable(test::sourceDir() / "assets/captions/bandai.json");
    EXPECT_EQ(table.contents.size(), 25u);
    constexpr int kSeeds = 4;
    const std::vector<std::string> styles = {"normal", "elderly", "happy"};
    const std::set<std::string> richContents(test::bandaiDataset2Contents().begin(),
                                             test::bandaiDataset2Contents().end());
    std::map<std::string, int> top1ByContent;
    for (const std::string& style : styles)
        for (int seed = 1; seed <= kSeeds; ++seed) {
            std::vector<DatasetText> candidates;  // one per content, in table order
            std::vector<std::string> contents;
            for (const auto& entry : table.contents) {
                const auto sentences = composeCaptions(table, entry.first, style);
                DatasetText text;
                text.caption = sentences[size_t(seed) % sentences.size()];
                std::stringstream tags(posTags(table, text.caption));
                for (std::string t; tags >> t;) text.tokens.push_back(t);
                candidates.push_back(text);
                contents.push_back(entry.first);
            }
            GenerationRequest request;
            for (const auto& c : candidates) request.prompts.push_back(c.caption);
            request.seconds = 6.0f;
            request.seed = uint64_t(seed);
            request.sampler = sampler;
            request.steps = steps;
            const auto generated = generator.generate(request);
            EXPECT_EQ(generated.size(), candidates.size());
            std::vector<const DatasetText*> texts;
            for (const auto& t : candidates) texts.push_back(&t);
            std::vector<const FeatureClip*> motions;
            for (const auto& g : generated) motions.push_back(&g.features);
            const torch::Tensor textEmbeddings = evaluator.embedTexts(texts);
            const torch::Tensor motionEmbeddings = evaluator.embedMotions(motions);
            for (size_t i = 0; i < generated.size(); ++i) {
                const torch::Tensor distances =
                    (textEmbeddings - motionEmbeddings[int64_t(i)]).norm(2, 1);
                const int64_t rank =  // 0 = nearest
                    (distances < distances[int64_t(i)]).sum().item<int64_t>();
                for (Tally* t : {&all, richContents.count(contents[i]) ? &rich : &sparse}) {
                    ++t->clips;
                    t->top1 += rank == 0;
                    t->top3 += rank < 3;
                }
                top1ByContent[contents[i]] += rank == 0;
                if (rank != 0)
                    std::printf(
                        "[ranking] %s seed %d: \"%s\" ranked %lld, nearest \"%s\"\n", style.c_str(),
                        seed, candidates[i].caption.c_str(), static_cast<long long>(rank) + 1,
                        candidates[size_t(distances.argmin().item<int64_t>())].caption.c_str());
            }
        }
    for (const auto& [content, n] : top1ByContent)
        std::printf("[ranking] %-20s top 1 in %d of %zu\n", content.c_str(), n,
                    kSeeds * styles.size());
    for (const auto& [name, t] : {std::pair<const char*, const Tally&>{"all", all},
                                  {"dataset 2's contents", rich},
                                  {"dataset 1's other contents", sparse}})
        std::printf("[ranking] %s %d steps, %s: %d clips, top 1 %d (%.3f), top 3 %d (%.3f)\n",
                    samplerChoiceName(sampler).c_str(), steps, name, t.clips, t.top1,
                    t.rate(t.top1), t.top3, t.rate(t.top3));
    return out;
}

}  // namespace

TEST_F(DefaultModel, ShippedEvaluatorRanksThePromptFirstForMostContents) {
    const Ranking r = rankPrompts(*generator_, kDefaultSampler, 10);
    const Tally &all = r.all, &rich = r.rich, &sparse = r.sparse;
    ASSERT_EQ(all.clips, 25 * 4 * 3);
    ASSERT_EQ(rich.clips, 10 * 4 * 3);
    EXPECT_GE(rich.rate(rich.top1), 0.80);
    EXPECT_GE(sparse.rate(sparse.top1), 0.12);
    EXPECT_GE(all.rate(all.top3), 0.68);
}

// The distilled student at its default 2 steps (one network evaluation each, where the
// teacher's default makes 10 steps of two): the evaluator recognises its clips about as often as
// the teacher's, and more often than the teacher's own 2 DDIM steps give (what distillation
// buys). Measured here: dataset 2's contents top 1 in 100 of 120 (the teacher's 10 steps: 107,
// its 2 DDIM steps: 80), top 3 in 220 of 300 (228; 210). The bounds leave room for another
// LibTorch build's rounding, as above.
TEST_F(DefaultModel, DistilledStudentRanksThePromptFirstInTwoSteps) {
    const auto student = generator_->student();
    ASSERT_TRUE(student.has_value()) << "the shipped model has no distilled student";
    EXPECT_EQ(student->defaultSteps, 2);
    const Ranking fast = rankPrompts(*generator_, SamplerChoice::kLcm, 2);
    ASSERT_EQ(fast.all.clips, 25 * 4 * 3);
    EXPECT_GE(fast.rich.rate(fast.rich.top1), 0.75);
    EXPECT_GE(fast.all.rate(fast.all.top3), 0.66);
    const Ranking fewSteps = rankPrompts(*generator_, SamplerChoice::kDdim, 2);
    EXPECT_GE(fast.rich.top1, fewSteps.rich.top1 + 8);
}
