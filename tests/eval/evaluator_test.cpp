// The evaluator on a tiny synthetic dataset whose captions determine the motion (8 verbs x 8
// adverbs, each a distinct frequency / channel pattern): contrastive training lifts R-precision
// far above chance, and the saved directory reloads to identical embeddings.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>

#include "come/skeleton/atomic_file.hpp"
#include "eval/evaluator_training.hpp"
#include "eval/t2m_protocol.hpp"
#include "support/shared_dir.hpp"

namespace ev = come::eval;

namespace {

const char* kVerbs[] = {"walks", "runs", "jumps", "waves", "kicks", "spins", "crawls", "dances"};
const char* kAdverbs[] = {"slowly", "quickly", "left", "right", "happily", "sadly", "up", "down"};

come::DatasetItem makeItem(int verb, int adverb, int copy, std::mt19937_64& rng) {
    come::DatasetItem item;
    item.name = item.id =
        "c" + std::to_string(verb) + "_" + std::to_string(adverb) + "_" + std::to_string(copy);
    const int frames = 40 + static_cast<int>(rng() % 5) * 4;
    item.startFrame = 0;
    item.endFrame = frames;
    item.features = come::FeatureClip(frames);
    std::normal_distribution<float> noise(0.0f, 0.3f);
    const float phase = static_cast<float>(rng() % 100) * 0.0628f;
    for (int f = 0; f < frames; ++f) {
        float* row = item.features.frame(f);
        for (int d = 0; d < come::kFeatureDim; ++d) row[d] = noise(rng);
        // the verb sets a frequency on channels 0..7, the adverb lights channel block 8..15
        const float wave =
            std::sin(0.15f * static_cast<float>(verb + 1) * static_cast<float>(f) + phase);
        for (int d = 0; d < 8; ++d) row[d] += 2.0f * wave;
        row[8 + adverb] += 2.0f;
    }
    come::DatasetText text;
    text.caption = std::string("a person ") + kVerbs[verb] + " " + kAdverbs[adverb];
    text.tokens = {"a/DET", "person/NOUN", std::string(kVerbs[verb]) + "/VERB",
                   std::string(kAdverbs[adverb]) + "/ADV"};
    item.texts.push_back(text);
    return item;
}

std::vector<const come::DatasetItem*> pointers(const std::vector<come::DatasetItem>& items) {
    std::vector<const come::DatasetItem*> out;
    for (const auto& i : items) out.push_back(&i);
    return out;
}

// 8 x 8 captions: 4 training clips each, one test clip each (no ties in a batch); the
// evaluator trained on the training clips in dir/evaluator.
struct SyntheticSplit {
    std::vector<come::DatasetItem> train, test;
};

SyntheticSplit makeSplit() {
    std::mt19937_64 rng(3);
    SyntheticSplit split;
    for (int v = 0; v < 8; ++v)
        for (int a = 0; a < 8; ++a) {
            for (int c = 0; c < 4; ++c) split.train.push_back(makeItem(v, a, c, rng));
            split.test.push_back(makeItem(v, a, 99, rng));
        }
    std::shuffle(split.test.begin(), split.test.end(), rng);
    return split;
}

int64_t trainSyntheticEvaluator(const SyntheticSplit& split, const std::filesystem::path& dir) {
    torch::manual_seed(0);
    torch::set_num_threads(1);
    ev::EvaluatorTrainingOptions options;
    options.model.wordDim = 32;
    options.model.posDim = 4;
    options.model.textHidden = 32;
    options.model.movementDim = 48;
    options.model.motionHidden = 48;
    options.model.embedDim = 32;
    options.train.steps = 200;
    options.train.batchSize = 32;
    options.train.lr = 3e-3;
    options.train.warmupSteps = 10;
    options.train.emaDecay = 0.0;
    options.train.valEvery = 0;
    options.train.checkpointEvery = 1000;
    options.train.progress = false;
    options.train.threads = 1;
    return ev::trainEvaluator(pointers(split.train), {}, options, dir / "run", dir / "evaluator",
                              {{"data", "synthetic"}})
        .steps;
}

}  // namespace

TEST(Evaluator, ContrastiveTrainingBeatsChanceAndReloads) {
    const SyntheticSplit split = makeSplit();
    const auto& test = split.test;
    const auto dir = come::test::scratchDir("eval_evaluator");
    EXPECT_EQ(trainSyntheticEvaluator(split, dir), 200);

    ev::TrainedEvaluator loaded = ev::TrainedEvaluator::load(dir / "evaluator");
    const auto q = ev::evaluatorQuality(loaded, pointers(test));
    EXPECT_EQ(q.clips, 64);
    // chance: 1/32, 2/32, 3/32
    EXPECT_GT(q.top1, 0.3) << "top1 " << q.top1;
    EXPECT_GT(q.top3, 0.5) << "top3 " << q.top3;
    EXPECT_GT(q.mmDist, 0.0);

    // A second load embeds identically (weights, vocabulary and Mean/Std round-trip).
    ev::TrainedEvaluator again = ev::TrainedEvaluator::load(dir / "evaluator");
    std::vector<const come::FeatureClip*> clips = {&test[0].features, &test[1].features};
    EXPECT_TRUE(torch::equal(loaded.embedMotions(clips), again.embedMotions(clips)));
    std::vector<const come::DatasetText*> texts = {&test[0].texts[0]};
    EXPECT_TRUE(torch::equal(loaded.embedTexts(texts), again.embedTexts(texts)));
}

TEST(Evaluator, RejectsBrokenDirectory) {
    const auto dir = come::test::scratchDir("eval_evaluator_broken");
    EXPECT_THROW(ev::TrainedEvaluator::load(dir), std::runtime_error);
    come::writeFileAtomically(dir / "evaluator.json", R"({"format": "come-evaluator", "version": 1,
        "config": {"word_vocab": 10, "pos_vocab": 5, "embed_dim": -3}})");
    try {
        ev::TrainedEvaluator::load(dir);
        FAIL() << "expected an error";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("embed_dim"), std::string::npos) << e.what();
    }
}

// The T2M protocol judged against sources whose answers are known: the test clips themselves
// score like real motion (MModality 0: every sample the same clip); real clips of the wrong
// captions keep FID near real motion's but lose R-precision to chance; noise loses both.
TEST(T2mProtocol, OracleWrongAndNoiseSources) {
    const SyntheticSplit split = makeSplit();
    const auto dir = come::test::scratchDir("eval_t2m_protocol");
    trainSyntheticEvaluator(split, dir);
    ev::TrainedEvaluator evaluator = ev::TrainedEvaluator::load(dir / "evaluator");
    ev::T2mOptions options;
    options.repeats = 3;
    options.mmCaptions = 8;
    options.mmSamples = 3;
    options.mmPairs = 2;
    options.diversityPairs = 30;
    // Two content labels, half the clips each, for the per-content R-precision.
    std::vector<come::DatasetItem> labelled = split.test;
    for (size_t i = 0; i < labelled.size(); ++i) labelled[i].content = i % 2 ? "odd" : "even";
    ev::T2mProtocol protocol(evaluator, pointers(labelled), options);
    EXPECT_EQ(protocol.clips(), 64u);
    EXPECT_EQ(protocol.generatedMotions(), 3 * (64 + 8 * 3));

    std::map<std::string, size_t> byCaption;
    for (size_t i = 0; i < split.test.size(); ++i) byCaption[split.test[i].texts[0].caption] = i;
    auto clipOf = [&](size_t index, int frames) {
        const come::FeatureClip& source = split.test[index].features;
        const int f = std::min(frames, source.frames);
        come::FeatureClip clip(f);
        std::copy(source.values.begin(), source.values.begin() + f * come::kFeatureDim,
                  clip.values.begin());
        return clip;
    };
    auto source = [&](int shift) -> ev::MotionSource {
        return [&, shift](const std::vector<std::string>& captions, const std::vector<int>& frames,
                          uint64_t) {
            std::vector<come::FeatureClip> out;
            for (size_t i = 0; i < captions.size(); ++i) {
                const size_t index =
                    (byCaption.at(captions[i]) + static_cast<size_t>(shift)) % split.test.size();
                out.push_back(clipOf(index, frames[i]));
            }
            return out;
        };
    };
    const ev::T2mRow gt = protocol.groundTruth("Real motion");
    const ev::T2mRow oracle = protocol.model("oracle", source(0));
    const ev::T2mRow wrong = protocol.model("wrong", source(1));
    std::mt19937_64 rng(9);
    const ev::T2mRow noise = protocol.model("noise", [&](const std::vector<std::string>& captions,
                                                         const std::vector<int>& frames, uint64_t) {
        std::normal_distribution<float> n(0.0f, 1.0f);
        std::vector<come::FeatureClip> out;
        for (size_t i = 0; i < captions.size(); ++i) {
            come::FeatureClip c(frames[i]);
            for (float& v : c.values) v = n(rng);
            out.push_back(std::move(c));
        }
        return out;
    });

    EXPECT_GT(gt.top3.mean, 0.5);
    EXPECT_NEAR(oracle.top3.mean, gt.top3.mean, 0.1);
    EXPECT_LT(oracle.fid.mean, 0.5 * noise.fid.mean);
    ASSERT_TRUE(oracle.mmodality.has_value());
    EXPECT_NEAR(oracle.mmodality->mean, 0.0, 1e-5);  // float32 embeddings in different batches
    EXPECT_FALSE(gt.mmodality.has_value());
    EXPECT_GT(noise.mmodality->mean, 0.0);
    EXPECT_LT(wrong.top3.mean, 0.3);  // chance is 3/32
    EXPECT_LT(wrong.fid.mean, 0.5 * noise.fid.mean);
    EXPECT_LT(noise.top3.mean, 0.3);
    EXPECT_NEAR(oracle.diversity.mean, gt.diversity.mean, 0.25 * gt.diversity.mean);

    // Per content: every pair counted once per repeat (64 clips are two whole batches), and the
    // contents' hits together are the overall top-3 rate.
    for (const ev::T2mRow* row : {&gt, &oracle, &wrong}) {
        SCOPED_TRACE(row->name);
        ASSERT_EQ(row->top3ByContent.size(), 2u);
        int64_t pairs = 0, hits = 0;
        for (const auto& [content, c] : row->top3ByContent) {
            EXPECT_EQ(c.pairs, 3 * 32) << content;
            pairs += c.pairs;
            hits += c.hits;
        }
        EXPECT_NEAR(double(hits) / double(pairs), row->top3.mean, 1e-12);
    }
    EXPECT_LT(wrong.top3ByContent.at("odd").rate(), oracle.top3ByContent.at("odd").rate());
}
