// The stage trainers end to end on a tiny HumanML3D-layout dataset built from the real reference
// clip 012314 (170 frames) and its mirror: MoCMAE overfits, resume is exact, the text encoder
// and a small ccDIT learn two captions, the packaged model loads and generates deterministic
// clips of the requested length, and `come generate` writes the same clip.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "come/skeleton/atomic_file.hpp"
#include "come/skeleton/features.hpp"
#include "come/skeleton/joint_targets.hpp"
#include "come/skeleton/mirror.hpp"
#include "come/skeleton/normalization.hpp"
#include "come/skeleton/npy.hpp"
#include "come/skeleton/trajectory.hpp"
#include "runtime/generator.hpp"
#include "runtime/model_directory.hpp"
#include "runtime/request_validation.hpp"
#include "support/sentence_encoder_dir.hpp"
#include "support/shared_dir.hpp"
#include "train/stages/ccdit_stage.hpp"
#include "train/stages/controlnet_stage.hpp"
#include "train/stages/decoder_stage.hpp"
#include "train/stages/finetune_pipeline.hpp"
#include "train/stages/lcm_stage.hpp"
#include "train/stages/motion_batches.hpp"
#include "train/stages/packaging.hpp"
#include "train/stages/stage_config.hpp"
#include "train/stages/text_source.hpp"
#include "train/stages/text_stage.hpp"
#include "train/training_log.hpp"

namespace fs = std::filesystem;
using namespace come;

namespace {

const char* kOriginal = "the original clip";
const char* kMirrored = "the mirrored clip";

void writeText(const fs::path& path, const std::string& text) {
    writeFileAtomically(path, text);
}

std::string captionLine(const std::string& caption) {
    std::string tokens;
    size_t start = 0;
    while (start < caption.size()) {
        size_t end = caption.find(' ', start);
        if (end == std::string::npos) end = caption.size();
        tokens += (tokens.empty() ? "" : " ") + caption.substr(start, end - start) + "/OTHER";
        start = end + 1;
    }
    return caption + "#" + tokens + "#0.0#0.0\n";
}

// A: the reference clip, B: its mirror (a different, real motion); for the autoencoder also two
// overlapping crops. Mean/Std are HumanML3D's.
fs::path makeDataset(const fs::path& reference, const fs::path& dir, bool withCrops) {
    const fs::path root = reference.parent_path().parent_path();
    fs::create_directories(dir / "new_joint_vecs");
    fs::create_directories(dir / "texts");
    const FeatureClip a = readFeatureClip(reference);
    const FeatureClip b = mirrorFeatures(a);
    writeFeatureClip(dir / "new_joint_vecs" / "A.npy", a);
    writeFeatureClip(dir / "new_joint_vecs" / "B.npy", b);
    writeText(dir / "texts" / "A.txt", captionLine(kOriginal));
    writeText(dir / "texts" / "B.txt", captionLine(kMirrored));
    std::string ids = "A\nB\n";
    if (withCrops) {
        for (int c = 0; c < 2; ++c) {
            FeatureClip crop(100);
            std::copy(a.frame(c * 70), a.frame(c * 70 + 100), crop.values.begin());
            const std::string id = "C" + std::to_string(c);
            writeFeatureClip(dir / "new_joint_vecs" / (id + ".npy"), crop);
            writeText(dir / "texts" / (id + ".txt"), captionLine(kOriginal));
            ids += id + "\n";
        }
    }
    writeText(dir / "train.txt", ids);
    writeText(dir / "val.txt", ids);
    fs::copy_file(root / "Mean.npy", dir / "Mean.npy", fs::copy_options::overwrite_existing);
    fs::copy_file(root / "Std.npy", dir / "Std.npy", fs::copy_options::overwrite_existing);
    return dir;
}

stages::MocmaeStageConfig tinyMocmae(int64_t steps) {
    auto c = stages::MocmaeStageConfig::byName("tiny");
    c.model.dropout = 0.0;
    c.train.steps = steps;
    c.train.progress = false;
    c.train.threads = 1;  // ctest runs two test processes at once on 2 cores
    return c;
}

// Mean squared reconstruction error (normalised features) of every clip's centred window.
double reconstructionMse(model::MoCmae mocmae, const fs::path& data) {
    const auto clips = stages::loadMotionClips(data, "train");
    std::vector<int64_t> idx;
    for (int64_t i = 0; i < clips.size(); ++i) idx.push_back(i);
    const auto b = stages::evaluationBatch(clips, idx, 64, 4);
    torch::NoGradGuard g;
    const auto enc = mocmae->encode(b.x, b.frameMask);
    const auto rec = mocmae->decode(enc.mean, enc.latentMask, b.frameMask);
    const auto m = b.frameMask.unsqueeze(-1).to(torch::kFloat);
    return ((rec - b.x).pow(2) * m).sum().item<double>() / (m.sum().item<double>() * kFeatureDim);
}
// Of a MoCMAE run.
double reconstructionMse(const fs::path& run, const fs::path& data) {
    return reconstructionMse(stages::loadMocmaeRun(run).net, data);
}

std::string comeBinary() {
    const char* dir = std::getenv("COME_BIN_DIR");
    const fs::path bin = dir ? fs::path(dir) : test::binaryDir() / "bin";
    return (bin / "come").string();
}

// Smallest per-frame MSE between `x` (T, 263) and any window of `clip` (normalised).
double nearestWindowMse(const torch::Tensor& x, const torch::Tensor& clip) {
    const int64_t t = x.size(0);
    double best = 1e30;
    for (int64_t s = 0; s + t <= clip.size(0); s += 2)
        best = std::min(best, (clip.narrow(0, s, t) - x).pow(2).mean().item<double>());
    return best;
}

torch::Tensor normalisedTensor(FeatureClip clip, const NormalizationStats& stats) {
    normalize(clip, stats);
    return torch::from_blob(clip.values.data(), {clip.frames, kFeatureDim}, torch::kFloat).clone();
}

// Largest absolute difference of two equally long feature vectors (a CLI run may use another
// thread count than the test, which changes float summation order in the last bits).
float maxDifference(const std::vector<float>& a, const std::vector<float>& b) {
    EXPECT_EQ(a.size(), b.size());
    float worst = 0.0f;
    for (size_t i = 0; i < std::min(a.size(), b.size()); ++i)
        worst = std::max(worst, std::abs(a[i] - b[i]));
    return worst;
}

}  // namespace

// Every shipped ccDIT stage file parses; the hybrid recipes rewrite captions with the shipped
// synonym table (read relative to the stage file), and the round trip keeps the table itself.
TEST(StageConfig, ShippedCcditFilesParse) {
    const fs::path configs = test::sourceDir() / "tools/train/configs";
    int checked = 0;
    for (const auto& entry : fs::directory_iterator(configs)) {
        const std::string name = entry.path().filename().string();
        if (name.size() < 11 || name.substr(name.size() - 11) != "_ccdit.json") continue;
        const auto c = stages::CcditStageConfig::fromJson(
            nlohmann::json::parse(readFileLimited(entry.path(), 1 << 20)), entry.path().string());
        const bool hybrid = name.rfind("hybrid", 0) == 0;
        EXPECT_EQ(c.augmentation.enabled(), hybrid) << name;
        if (hybrid) {
            EXPECT_GE(c.augmentation.synonyms.size(), 60u) << name;
        }
        const auto back = stages::CcditStageConfig::fromJson(c.toJson(), "round trip");
        EXPECT_EQ(back.toJson(), c.toJson()) << name;
        ++checked;
    }
    EXPECT_GE(checked, 4);  // default, sentence, hybrid, hybrid_scratch
}

TEST(StageConfig, JsonOverridesAndErrors) {
    const auto c = stages::MocmaeStageConfig::fromJson(
        nlohmann::json::parse(R"({"base":"tiny","model":{"maskRatio":0.3},"train":{"steps":7}})"),
        "cfg.json");
    EXPECT_EQ(c.base, "tiny");
    EXPECT_EQ(c.train.steps, 7);
    EXPECT_DOUBLE_EQ(c.model.maskRatio, 0.3);
    EXPECT_EQ(c.model.width, model::modelConfigByName("tiny").mocmae.width);
    // The round trip keeps every field.
    const auto back = stages::MocmaeStageConfig::fromJson(c.toJson(), "round trip");
    EXPECT_EQ(back.toJson(), c.toJson());
    EXPECT_THROW(stages::MocmaeStageConfig::fromJson(nlohmann::json::parse(R"({"bogus":1})"), "x"),
                 std::runtime_error);
    EXPECT_THROW(stages::MocmaeStageConfig::fromJson(
                     nlohmann::json::parse(R"({"model":{"maskRatio":"half"}})"), "x"),
                 std::runtime_error);
    EXPECT_THROW(
        stages::CcditStageConfig::fromJson(nlohmann::json::parse(R"({"base":"huge"})"), "x"),
        std::runtime_error);
    const auto control = stages::ControlNetStageConfig::fromJson(
        nlohmann::json::parse(R"({"base":"tiny","control_target":"decoded"})"), "c.json");
    EXPECT_EQ(control.controlTarget, "decoded");
    EXPECT_EQ(stages::ControlNetStageConfig::fromJson(control.toJson(), "round trip").toJson(),
              control.toJson());
    EXPECT_EQ(stages::ControlNetStageConfig::byName("tiny").controlTarget, "path");
    const auto decoder = stages::DecoderStageConfig::fromJson(
        nlohmann::json::parse(R"({"base":"tiny","root_position_weight":0.5})"), "d.json");
    EXPECT_DOUBLE_EQ(decoder.rootPositionWeight, 0.5);
    EXPECT_EQ(stages::DecoderStageConfig::fromJson(decoder.toJson(), "round trip").toJson(),
              decoder.toJson());
    EXPECT_THROW(stages::DecoderStageConfig::fromJson(
                     nlohmann::json::parse(R"({"root_position_weight":-1})"), "d.json"),
                 std::runtime_error);
    EXPECT_THROW(stages::ControlNetStageConfig::fromJson(
                     nlohmann::json::parse(R"({"control_target":"nearest"})"), "c.json"),
                 std::runtime_error);
    const auto balanced = stages::CcditStageConfig::fromJson(
        nlohmann::json::parse(R"({"base":"tiny","balance":{"by":"content","power":0.5}})"),
        "b.json");
    EXPECT_EQ(balanced.balance.by, "content");
    EXPECT_DOUBLE_EQ(balanced.balance.power, 0.5);
    EXPECT_EQ(stages::CcditStageConfig::fromJson(balanced.toJson(), "round trip").toJson(),
              balanced.toJson());
    EXPECT_FALSE(stages::CcditStageConfig::byName("tiny").balance.enabled());
    EXPECT_THROW(stages::ControlNetStageConfig::fromJson(
                     nlohmann::json::parse(R"({"balance":{"by":"mood"}})"), "c.json"),
                 std::runtime_error);
    const auto paper = stages::CcditStageConfig::byName("paper");
    EXPECT_EQ(paper.model.width, 512);
    EXPECT_EQ(paper.model.depth, 10);
    EXPECT_DOUBLE_EQ(paper.train.lr, 1e-4);
    EXPECT_EQ(paper.train.warmupSteps, 100);
    EXPECT_DOUBLE_EQ(paper.train.emaDecay, 0.999);
}

TEST(StageLoss, StableMinSnrWeightsPerTarget) {
    model::CcditConfig c;
    const auto snr = torch::tensor({0.0, 0.5, 4.0, 100.0}, torch::kDouble);
    const auto wv = stages::diffusionLossWeights(c, snr);
    // Eq. 9: min(SNR, 4) / (SNR + 2).
    EXPECT_NEAR(wv[0].item<double>(), 0.0, 1e-12);
    EXPECT_NEAR(wv[1].item<double>(), 0.5 / 2.5, 1e-9);
    EXPECT_NEAR(wv[3].item<double>(), 4.0 / 102.0, 1e-9);
    c.target = "eps";
    const auto we = stages::diffusionLossWeights(c, snr);
    EXPECT_TRUE(std::isfinite(we[0].item<double>()));
    // Equal weighting in x0 terms: w_eps * SNR == w_v * (1 + SNR).
    EXPECT_NEAR(we[2].item<double>() * 4.0, wv[2].item<double>() * 5.0, 1e-9);
    c.useStableMinSnr = false;
    EXPECT_TRUE(torch::equal(stages::diffusionLossWeights(c, snr), torch::ones_like(snr)));
}

TEST(MocmaeStage, OverfitsRealClips) {
    COME_REQUIRE_SHARED(reference, "data/humanml3d-reference/new_joint_vecs/012314.npy");
    const fs::path dir = test::scratchDir("stages_overfit");
    const fs::path data = makeDataset(reference, dir / "data", true);
    stages::StageOptions o;
    o.data = data;
    o.out = dir / "run0";
    auto untrained = tinyMocmae(1);  // one step at a negligible rate: the initial network
    untrained.train.lr = 1e-12;
    untrained.train.emaDecay = 0.0;
    stages::trainMocmae(untrained, o);
    const double before = reconstructionMse(o.out, data);
    o.out = dir / "run";
    auto config = tinyMocmae(300);
    config.train.lr = 3e-3;
    config.train.emaDecay = 0.9;
    const auto r = stages::trainMocmae(config, o);
    EXPECT_EQ(r.run.endStep, 300);
    EXPECT_TRUE(fs::exists(o.out / "log.jsonl"));
    EXPECT_TRUE(fs::exists(o.out / "Mean.npy"));
    const double after = reconstructionMse(o.out, data);
    std::printf("MoCMAE reconstruction MSE (normalised): %.4f -> %.4f\n", before, after);
    EXPECT_LT(after, 0.35 * before);
    EXPECT_LT(after, 0.7);
}

TEST(MocmaeStage, ResumeContinuesIdentically) {
    COME_REQUIRE_SHARED(reference, "data/humanml3d-reference/new_joint_vecs/012314.npy");
    const fs::path dir = test::scratchDir("stages_resume");
    const fs::path data = makeDataset(reference, dir / "data", true);
    auto config = tinyMocmae(8);
    config.model.dropout = 0.1;  // the dropout stream must resume too
    config.train.checkpointEvery = 2;
    stages::StageOptions o;
    o.data = data;
    o.out = dir / "straight";
    stages::trainMocmae(config, o);
    o.out = dir / "resumed";
    o.maxStepsThisRun = 4;
    const auto first = stages::trainMocmae(config, o);
    EXPECT_TRUE(first.run.stoppedEarly);
    EXPECT_FALSE(fs::exists(stages::runWeightsPath(o.out)));
    o.maxStepsThisRun = -1;
    o.resume = true;
    const auto second = stages::trainMocmae(config, o);
    EXPECT_EQ(second.run.startStep, 4);
    const auto a = stages::loadRunWeights(dir / "straight");
    const auto b = stages::loadRunWeights(dir / "resumed");
    ASSERT_EQ(a.size(), b.size());
    for (const auto& [name, t] : a) {
        ASSERT_TRUE(b.count(name)) << name;
        EXPECT_TRUE(torch::equal(t, b.at(name))) << name;
    }
}

namespace {

// The pipeline's ccDIT stage: tiny, 400 steps, no dropout, one thread (ctest runs two test
// processes at once on 2 cores).
stages::CcditStageConfig tinyCcditConfig() {
    auto c = stages::CcditStageConfig::byName("tiny");
    c.model.dropout = 0.0;
    c.train.steps = 400;
    c.train.progress = false;
    c.train.threads = 1;
    return c;
}

}  // namespace

class Pipeline : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        try {
            trainPipeline();
        } catch (const std::exception& e) {
            error_ = new std::string(e.what());  // reported as a failure by every test
        }
    }
    static void trainPipeline() {
        const auto shared = test::sharedDir();
        if (!shared) return;
        const fs::path reference = *shared / "data/humanml3d-reference/new_joint_vecs/012314.npy";
        if (!fs::exists(reference)) return;
        dir_ = new fs::path(test::scratchDir("stages_pipeline"));
        const fs::path data = makeDataset(reference, *dir_ / "data", false);
        stages::StageOptions o;
        o.data = data;
        o.out = *dir_ / "mocmae";
        auto m = tinyMocmae(200);
        m.train.lr = 3e-3;
        m.train.emaDecay = 0.9;
        stages::trainMocmae(m, o);
        auto t = stages::TextStageConfig::byName("tiny");
        t.train.progress = false;
        t.train.threads = 1;  // ctest runs two test processes at once on 2 cores
        o.out = *dir_ / "text";
        stages::trainTextEncoder(t, *dir_ / "mocmae", o);
        auto c = tinyCcditConfig();
        o.out = *dir_ / "ccdit";
        stages::trainCcdit(c, {*dir_ / "mocmae", *dir_ / "text", std::nullopt}, o);
    }
    static void TearDownTestSuite() {
        delete dir_;
        dir_ = nullptr;
        delete error_;
        error_ = nullptr;
    }
    void SetUp() override {
        if (error_) FAIL() << "training the pipeline failed: " << *error_;
        if (!dir_) GTEST_SKIP() << "../shared/data/humanml3d-reference not found; skipping";
    }
    static fs::path* dir_;
    static std::string* error_;
};
fs::path* Pipeline::dir_ = nullptr;
std::string* Pipeline::error_ = nullptr;

TEST_F(Pipeline, TextEncoderRetrievesItsClips) {
    const auto frozen = stages::loadTextRun(*dir_ / "text");
    const auto enc = frozen.encoder->encode({kOriginal, kMirrored, ""});
    EXPECT_EQ(enc.sentence.size(0), 3);
    EXPECT_TRUE(enc.unknownWords[0].empty());
    const auto unknown = frozen.encoder->encode({"the original cartwheel"}).unknownWords[0];
    ASSERT_EQ(unknown.size(), 1u);
    EXPECT_EQ(unknown[0], "cartwheel");
    // The two captions are told apart.
    const auto s = enc.sentence;
    EXPECT_LT(torch::cosine_similarity(s[0], s[1], 0).item<double>(), 0.99);
}

namespace {

// Each sample of the two captions (seed 5, 3.2 s) and its nearest-window MSE (normalised
// features) to the training clips A and B.
struct Wordings {  // the prompts that ask for clip A and for clip B
    std::string a = kOriginal, b = kMirrored;
};
struct SampleDistance {
    std::string prompt;
    int sample = 0, frames = 0;
    double toA = 0.0, toB = 0.0;
};
std::vector<SampleDistance> sampleDistances(const Generator& generator, const fs::path& data,
                                            int samplesPerPrompt,
                                            SamplerChoice sampler = kDefaultSampler, int steps = 10,
                                            const Wordings& wordings = {}) {
    GenerationRequest request;
    request.prompts = {wordings.a, wordings.b};
    request.seconds = 3.2f;
    request.seed = 5;
    request.samplesPerPrompt = samplesPerPrompt;
    request.sampler = sampler;
    request.steps = steps;
    const auto stats = loadNormalizationStats(data / "Mean.npy", data / "Std.npy");
    const auto a = normalisedTensor(readFeatureClip(data / "new_joint_vecs/A.npy"), stats);
    const auto b = normalisedTensor(readFeatureClip(data / "new_joint_vecs/B.npy"), stats);
    std::vector<SampleDistance> out;
    for (const auto& clip : generator.generate(request)) {
        const auto x = normalisedTensor(clip.features, stats);
        out.push_back({clip.prompt, clip.sample, clip.features.frames, nearestWindowMse(x, a),
                       nearestWindowMse(x, b)});
    }
    return out;
}

// Each caption's samples are nearer (best-matching window, normalised features) to its own
// training clip than to the other: the model learned which caption is which motion.
void expectEachCaptionsOwnClip(const Generator& generator, const fs::path& data,
                               SamplerChoice sampler = kDefaultSampler, int steps = 10,
                               const Wordings& wordings = {}) {
    const auto clips = sampleDistances(generator, data, 2, sampler, steps, wordings);
    ASSERT_EQ(clips.size(), 4u);
    for (const auto& clip : clips) {
        EXPECT_EQ(clip.frames, 64);
        const double da = clip.toA, db = clip.toB;
        std::printf("\"%s\" sample %d: nearest-window MSE original %.3f, mirrored %.3f\n",
                    clip.prompt.c_str(), clip.sample, da, db);
        if (clip.prompt == wordings.a)
            EXPECT_LT(da, db);
        else
            EXPECT_LT(db, da);
    }
}

}  // namespace

TEST_F(Pipeline, CcditGeneratesEachCaptionsOwnClip) {
    expectEachCaptionsOwnClip(*Generator::load(*dir_ / "ccdit" / "model"), *dir_ / "data");
}

TEST_F(Pipeline, PackagedModelLoadsAndIsDeterministic) {
    const fs::path model = *dir_ / "packaged";
    stages::PackageInputs in;
    in.mocmaeRun = *dir_ / "mocmae";
    in.textRun = *dir_ / "text";
    in.ccditRun = *dir_ / "ccdit";
    in.data = *dir_ / "data";
    in.storeHalf = true;
    stages::packageModel(in, model);
    for (const char* f :
         {"model.json", "mocmae.safetensors", "ccdit.safetensors", "text_encoder.safetensors",
          "vocabulary.json", "Mean.npy", "Std.npy", "MODEL_CARD.md"})
        EXPECT_TRUE(fs::exists(model / f)) << f;
    const std::string card = readFileLimited(model / "MODEL_CARD.md", 1 << 20);
    EXPECT_NE(card.find("| ccDIT | 400 |"), std::string::npos) << card;
    EXPECT_EQ(card.find(fs::absolute(*dir_).string()), std::string::npos)
        << "the card names the machine's folder";
    const auto generator = Generator::load(model);
    // The training captions travel with the model: a training caption is its own nearest.
    const auto familiar = generator->familiarity(kMirrored, 2);
    ASSERT_EQ(familiar.nearest.size(), 2u);
    EXPECT_EQ(familiar.nearest[0].caption, kMirrored);
    EXPECT_GT(familiar.nearest[0].similarity, 0.999f);
    EXPECT_GE(familiar.nearest[0].similarity, familiar.nearest[1].similarity);
    EXPECT_TRUE(familiar.familiar);
    const auto examples = generator->examplePrompts();
    EXPECT_EQ(examples.size(), 2u);
    GenerationRequest request;
    request.prompts = {kOriginal};
    request.seconds = 2.4f;
    request.seed = 11;
    request.steps = 6;
    const auto one = generator->generate(request);
    const auto two = generator->generate(request);
    ASSERT_EQ(one.size(), 1u);
    EXPECT_EQ(one[0].features.frames, 48);
    EXPECT_EQ(one[0].joints.frames, 48);
    EXPECT_EQ(one[0].features.values, two[0].features.values);
    request.seed = 12;
    EXPECT_NE(generator->generate(request)[0].features.values, one[0].features.values);
}

TEST_F(Pipeline, DecoderFineTuneKeepsTheLatentSpaceAndLowersTheError) {
    const fs::path base = *dir_ / "ccdit" / "model";
    auto config = stages::DecoderStageConfig::byName("tiny");
    config.train.progress = false;
    config.train.threads = 1;  // ctest runs two test processes at once on 2 cores
    config.train.steps = 500;
    config.train.lr = 3e-3;
    config.train.emaDecay = 0.0;
    stages::StageOptions o;
    o.data = *dir_ / "data";
    o.out = *dir_ / "decoder";
    stages::trainDecoder(config, base, o);
    const fs::path tuned = o.out / "model";

    const double before = reconstructionMse(loadModelDirectory(base).mocmae, o.data);
    const double after = reconstructionMse(loadModelDirectory(tuned).mocmae, o.data);
    std::printf("decoder fine-tune: reconstruction MSE %.4f -> %.4f\n", before, after);
    EXPECT_LT(after, 0.8 * before);
    // The encoder (and so every latent the ccDIT was trained on) is untouched; the decoder moved.
    const auto a = loadTensors(base / "mocmae.safetensors", false);
    const auto b = loadTensors(tuned / "mocmae.safetensors", false);
    ASSERT_EQ(a.size(), b.size());
    int decoderChanged = 0;
    for (const auto& [name, t] : a) {
        ASSERT_TRUE(b.count(name)) << name;
        if (name.rfind("encoder.", 0) == 0)
            EXPECT_TRUE(torch::equal(t, b.at(name))) << name;
        else if (!torch::equal(t, b.at(name)))
            ++decoderChanged;
    }
    EXPECT_GT(decoderChanged, 0);
    // The other stages are copied as they were.
    for (const char* f : {"ccdit.safetensors", "text_encoder.safetensors", "model.json"})
        EXPECT_EQ(readFileLimited(base / f, 1 << 26), readFileLimited(tuned / f, 1 << 26)) << f;
    GenerationRequest request;
    request.prompts = {kOriginal};
    request.seconds = 2.4f;
    request.seed = 11;
    request.steps = 6;
    EXPECT_EQ(Generator::load(tuned)->generate(request)[0].features.frames, 48);

    // root_position_weight adds that weight x the logged pelvis path error to the loss.
    const double velocityWeight = loadModelDirectory(base).manifest.config.mocmae.velocityWeight;
    config.rootPositionWeight = 2.0;
    config.train.steps = 10;
    o.out = *dir_ / "decoder_pelvis";
    stages::trainDecoder(config, base, o);
    std::ifstream log(o.out / "log.jsonl");
    int logged = 0;
    for (std::string line; std::getline(log, line);) {
        const auto j = nlohmann::json::parse(line);
        if (!j.contains("train")) continue;
        const auto& t = j["train"];
        const double expected = t["rec"].get<double>() + velocityWeight * t["vel"].get<double>() +
                                2.0 * t["pelvis_err_m"].get<double>();
        EXPECT_NEAR(t["loss"].get<double>(), expected, 1e-4 * expected) << line;
        EXPECT_GT(t["pelvis_err_m"].get<double>(), 0.0) << line;
        ++logged;
    }
    EXPECT_GT(logged, 0);

    // A dataset with its own Mean/Std (any dataset a studio imports) is normalised by the
    // model's statistics, not its own: the same run on it logs the same losses.
    const fs::path other = *dir_ / "other_stats";
    fs::create_directories(other);
    fs::copy(o.data, other, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
    NormalizationStats shifted = loadNormalizationStats(other / "Mean.npy", other / "Std.npy");
    for (float& v : shifted.mean) v += 0.5f;
    for (float& v : shifted.std) v *= 2.0f;
    saveNormalizationStats(shifted, other / "Mean.npy", other / "Std.npy");
    o.data = other;
    o.out = *dir_ / "decoder_other";
    stages::trainDecoder(config, base, o);
    const auto same = train::readTrainingLog(*dir_ / "decoder_pelvis" / "log.jsonl");
    const auto shiftedRun = train::readTrainingLog(o.out / "log.jsonl");
    ASSERT_EQ(same.size(), shiftedRun.size());
    for (size_t i = 0; i < same.size(); ++i)
        for (const auto& [key, value] : same[i].train)
            EXPECT_NEAR(shiftedRun[i].train.at(key), value, 1e-4 * (1.0 + std::abs(value)))
                << key << " at step " << same[i].step;
}

// The ccDIT on the pretrained sentence encoder: trained with each caption encoded once, packaged
// with the encoder's own folder inside the model (a copy of the folder is a complete model), it
// generates each caption's own clip and tells a familiar prompt from an unrelated one.
TEST_F(Pipeline, SentenceEncoderCcditGeneratesEachCaptionsOwnClip) {
    COME_REQUIRE_SENTENCE_ENCODER(encoder);
    stages::StageOptions o;
    o.data = *dir_ / "data";
    o.out = *dir_ / "ccdit-sentence";
    auto c = tinyCcditConfig();
    stages::trainCcdit(c, {*dir_ / "mocmae", encoder, std::nullopt}, o);
    const fs::path copied = *dir_ / "sentence-model-copy";
    fs::remove_all(copied);
    fs::copy(o.out / "model", copied, fs::copy_options::recursive);
    EXPECT_TRUE(fs::exists(copied / "sentence_encoder" / "model.safetensors"));
    EXPECT_FALSE(fs::exists(copied / "text_encoder.safetensors"));
    const auto manifest = loadModelDirectory(copied).manifest;
    EXPECT_EQ(manifest.textEncoder.kind, "sentence");
    EXPECT_EQ(manifest.config.ccdit.wordDim, 384);

    const auto generator = Generator::load(copied);
    expectEachCaptionsOwnClip(*generator, *dir_ / "data");
    EXPECT_TRUE(generator->familiarity(kOriginal, 1).familiar);
    const auto unrelated = generator->familiarity("Stock prices fell sharply today.", 2);
    EXPECT_FALSE(unrelated.familiar) << unrelated.nearest[0].similarity;
    EXPECT_NE(unfamiliarPromptWarning(unrelated).find("nothing like this"), std::string::npos);
    EXPECT_TRUE(unfamiliarPromptWarning(generator->familiarity(kOriginal, 1)).empty());
}

// The ccDIT on the hybrid encoder (the word encoder beside the sentence encoder), trained with
// caption augmentation: the model directory carries both encoders' files, generates each
// caption's own clip from its words, and from the augmented wordings it was trained on (words
// the word encoder does not know, so only the sentence encoder tells them apart); familiarity
// is judged in the sentence encoder's space; the packaged model's word half trains again.
TEST_F(Pipeline, HybridEncoderCcditLearnsTheAugmentedWordings) {
    COME_REQUIRE_SENTENCE_ENCODER(encoder);
    const fs::path hybrid = *dir_ / "hybrid-text.json";
    writeFileAtomically(hybrid, nlohmann::json{{"format", "come-hybrid-text"},
                                               {"version", 1},
                                               {"words", "text"},
                                               {"sentence", encoder.string()}}
                                    .dump());
    stages::StageOptions o;
    o.data = *dir_ / "data";
    o.out = *dir_ / "ccdit-hybrid";
    auto c = tinyCcditConfig();
    c.augmentation.probability = 0.5;
    c.augmentation.synonyms = {{"original", {"unaltered"}}, {"mirrored", {"reflected"}}};
    stages::trainCcdit(c, {*dir_ / "mocmae", hybrid, std::nullopt}, o);
    const fs::path model = o.out / "model";
    EXPECT_TRUE(fs::exists(model / "sentence_encoder" / "model.safetensors"));
    EXPECT_TRUE(fs::exists(model / "text_encoder.safetensors"));
    EXPECT_TRUE(fs::exists(model / "vocabulary.json"));
    const auto manifest = loadModelDirectory(model).manifest;
    EXPECT_EQ(manifest.textEncoder.kind, "hybrid");
    const auto words = stages::loadTextRun(*dir_ / "text");
    EXPECT_EQ(manifest.config.ccdit.wordDim, words.encoder->wordDim() + 384);
    EXPECT_EQ(manifest.config.ccdit.sentenceDim, words.encoder->sentenceDim() + 384);
    const nlohmann::json stage =
        nlohmann::json::parse(readFileLimited(o.out / "config.json", 1 << 20));
    EXPECT_EQ(stage.at("stage").at("caption_augmentation").at("synonyms").size(), 2u);

    const auto generator = Generator::load(model);
    expectEachCaptionsOwnClip(*generator, *dir_ / "data");
    expectEachCaptionsOwnClip(*generator, *dir_ / "data", kDefaultSampler, 10,
                              {"the unaltered clip", "the reflected clip"});
    EXPECT_TRUE(generator->familiarity(kOriginal, 1).familiar);
    EXPECT_FALSE(generator->familiarity("Stock prices fell sharply today.", 1).familiar);

    // A hybrid ccDIT started from the word-encoder model (`--init`): its weights, the text
    // inputs' widened with the new features' weights at zero; a different ccDIT is refused.
    auto start = c;
    start.train.steps = 1;
    start.train.lr = 1e-12;
    start.train.checkpointEvery = 1;
    o.out = *dir_ / "ccdit-hybrid-init";
    stages::trainCcdit(start, {*dir_ / "mocmae", hybrid, *dir_ / "ccdit" / "model"}, o);
    const auto base = loadModelDirectory(*dir_ / "ccdit" / "model");
    const auto started = stages::loadRunWeights(o.out);
    const int64_t baseWords = base.manifest.config.ccdit.wordDim;
    for (const auto& item : base.ccdit->named_parameters()) {
        const std::string& name = item.key();
        const torch::Tensor& t = item.value();
        const torch::Tensor& s = started.at(name);
        if (s.sizes() == t.sizes()) {
            EXPECT_LT((s - t).abs().max().item<float>(), 1e-5f) << name;
        } else {
            EXPECT_LT((s.narrow(1, 0, t.size(1)) - t).abs().max().item<float>(), 1e-5f) << name;
            EXPECT_LT(s.narrow(1, t.size(1), s.size(1) - t.size(1)).abs().max().item<float>(),
                      1e-5f)
                << name;
            EXPECT_TRUE(name == "word_proj.weight" || name == "sentence_embed.fc1.weight") << name;
        }
    }
    EXPECT_EQ(started.at("word_proj.weight").size(1), baseWords + 384);
    auto deeper = start;
    deeper.model.depth += 2;
    o.out = *dir_ / "ccdit-hybrid-init-deeper";
    EXPECT_THROW(
        stages::trainCcdit(deeper, {*dir_ / "mocmae", hybrid, *dir_ / "ccdit" / "model"}, o),
        std::runtime_error);

    // The packaged hybrid model's word half is a word source of its own.
    const auto source = stages::loadTextSource(model);
    EXPECT_EQ(source.spec.kind, "default");
    EXPECT_EQ(source.spec.config, manifest.textEncoder.config.at("words"));
    const auto a = source.encoder->encode({kMirrored}), b = words.encoder->encode({kMirrored});
    EXPECT_LT((a.words - b.words).abs().max().item<float>(), 1e-3f);
}

TEST_F(Pipeline, GenerateCommandEndToEnd) {
    const std::string come = comeBinary();
    if (!fs::exists(come)) FAIL() << come << " not found";
    const fs::path model = *dir_ / "ccdit" / "model";
    const fs::path out = *dir_ / "cli";
    fs::create_directories(out);
    const std::string cmd = come + " generate --model " + model.string() +
                            " --prompt \"the original clip\" --prompt \"the mirrored cartwheel\"" +
                            " --seconds 2.4 --cfg 2.5 --steps 6 --sampler dpmpp-sde --seed 3" +
                            " --out " + (out / "clip.npy").string() + " --joints " +
                            (out / "joints.npy").string() + " > " + (out / "log.txt").string() +
                            " 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << readFileLimited(out / "log.txt", 1 << 20);
    const std::string log = readFileLimited(out / "log.txt", 1 << 20);
    EXPECT_NE(log.find("cartwheel"), std::string::npos) << log;  // the unknown word is reported
    const auto clip0 = readFeatureClip(out / "clip_0.npy");
    EXPECT_EQ(clip0.frames, 48);
    EXPECT_EQ(readJointClip(out / "joints_1.npy").frames, 48);
    // The same clip as the C++ API for the same request.
    GenerationRequest request;
    request.prompts = {"the original clip", "the mirrored cartwheel"};
    request.seconds = 2.4f;
    request.steps = 6;
    request.sampler = SamplerChoice::kDpmppSde;  // as --sampler above, not the API's default
    request.seed = 3;
    const auto clips = Generator::load(model)->generate(request);
    EXPECT_LT(maxDifference(clips[0].features.values, clip0.values), 1e-4f);
    // Bad usage is refused without output.
    EXPECT_NE(std::system((come + " generate --model " + model.string() + " --prompt x --out " +
                           (out / "bad.txt").string() + " > /dev/null 2>&1")
                              .c_str()),
              0);
    EXPECT_FALSE(fs::exists(out / "bad.txt"));
}

// `come package --base-model DIR --example-prompts FILE`: the model's example prompts replaced
// (the card chooses them by its per-content checks); a bad file is refused naming it and
// nothing is written.
TEST_F(Pipeline, PackageReplacesTheExamplePrompts) {
    const std::string come = comeBinary();
    if (!fs::exists(come)) FAIL() << come << " not found";
    const fs::path model = *dir_ / "ccdit" / "model";
    const fs::path out = *dir_ / "examples";
    fs::create_directories(out);
    const auto package = [&](const std::string& json, const fs::path& target) {
        writeFileAtomically(out / "prompts.json", json);
        const std::string cmd = come + " package --base-model " + model.string() +
                                " --example-prompts " + (out / "prompts.json").string() +
                                " --out " + target.string() + " > " + (out / "log.txt").string() +
                                " 2>&1";
        return std::system(cmd.c_str());
    };
    ASSERT_EQ(package(R"(["the original clip", "A person walks forward."])", out / "model"), 0)
        << readFileLimited(out / "log.txt", 1 << 20);
    EXPECT_EQ(Generator::load(out / "model")->examplePrompts(),
              (std::vector<std::string>{"the original clip", "A person walks forward."}));
    EXPECT_NE(Generator::load(model)->examplePrompts(),
              Generator::load(out / "model")->examplePrompts());  // the base model is untouched
    for (const std::string& bad :
         {std::string("{}"), std::string("[]"), std::string("[1]"), std::string("[\"\"]"),
          std::string("[\"a\\u0007b\"]"), "[\"" + std::string(70000, 'a') + "\"]"}) {
        EXPECT_NE(package(bad, out / "refused"), 0) << bad;
        EXPECT_NE(readFileLimited(out / "log.txt", 1 << 20).find("prompts.json"), std::string::npos)
            << readFileLimited(out / "log.txt", 1 << 20);
        EXPECT_FALSE(fs::exists(out / "refused"));
    }
}

namespace {

// The value `key` of the last validation record in RUN/log.jsonl.
double lastValidation(const fs::path& run, const std::string& key) {
    std::ifstream in(run / "log.jsonl");
    std::string line;
    double value = -1.0;
    while (std::getline(in, line)) {
        const auto j = nlohmann::json::parse(line);
        if (j.contains("val") && j["val"].contains(key)) value = j["val"][key].get<double>();
    }
    EXPECT_GE(value, 0.0) << run.string() << ": no validation value " << key;
    return value;
}

// Mean pelvis distance (m) of a generated clip to a target path over its constrained frames.
double pelvisError(const GeneratedClip& clip, const PelvisTrajectory& path) {
    double sum = 0.0;
    int count = 0;
    for (int t = 0; t < clip.joints.frames && t < static_cast<int>(path.mask.size()); ++t) {
        if (!path.mask[size_t(t)]) continue;
        sum += glm::length(clip.joints.at(t, 0) - path.positions[size_t(t)]);
        ++count;
    }
    return sum / std::max(count, 1);
}

}  // namespace

TEST_F(Pipeline, ControlNetStartsAsCcditAndLearnsThePath) {
    // Target: the mirrored clip's own pelvis path, asked for with the original clip's caption,
    // so the control has to move the motion away from what the text alone gives.
    const FeatureClip b = readFeatureClip(*dir_ / "data/new_joint_vecs/B.npy");
    const JointClip bJoints = jointsFromFeatures(b);
    PelvisTrajectory path;
    for (int t = 0; t < 64; ++t) {
        path.positions.push_back(bJoints.at(t, 0));
        path.mask.push_back(1);
    }
    GenerationRequest request;
    request.prompts = {kOriginal};
    request.seconds = 3.2f;
    request.seed = 9;
    request.steps = 8;

    auto config = stages::ControlNetStageConfig::byName("tiny");
    config.train.progress = false;
    config.train.threads = 1;  // ctest runs two test processes at once on 2 cores
    config.denseFraction = 1.0;
    config.sparseFraction = 0.0;
    stages::StageOptions o;
    o.data = *dir_ / "data";
    o.out = *dir_ / "controlnet0";
    config.train.steps = 1;  // one step at a negligible rate: the freshly copied branch
    config.train.lr = 1e-12;
    config.train.emaDecay = 0.0;
    stages::trainControlNet(config, *dir_ / "ccdit" / "model", o);
    const auto untrained = Generator::load(o.out / "model");
    ASSERT_TRUE(untrained->hasControlNet());
    const auto plain = Generator::load(*dir_ / "ccdit" / "model")->generate(request);
    request.trajectory = path;
    request.fitTrajectory = false;  // the ControlNet's own path (the fit is checked below)
    request.guidance = 0.0f;        // and no sampling-time guidance towards it
    const auto atInit = untrained->generate(request);
    // Zero-initialised output layers: the controlled model starts as the plain one.
    EXPECT_LT(maxDifference(atInit[0].features.values, plain[0].features.values), 1e-5f);

    o.out = *dir_ / "controlnet";
    config.train.steps = 200;
    config.train.lr = 1e-3;
    config.train.emaDecay = 0.9;
    stages::trainControlNet(config, *dir_ / "ccdit" / "model", o);
    const auto trained = Generator::load(o.out / "model")->generate(request);
    // The overfit, measured where training measures it: the pelvis error of the decoded clean
    // prediction under dense control, on fixed draws (the validation pass of each run).
    const double before = lastValidation(*dir_ / "controlnet0", "pelvis_err_m");
    const double after = lastValidation(o.out, "pelvis_err_m");
    std::printf(
        "ControlNet validation pelvis error: %.3f m -> %.3f m; sampled clip: %.3f m -> "
        "%.3f m\n",
        before, after, pelvisError(atInit[0], path), pelvisError(trained[0], path));
    EXPECT_LT(after, 0.8 * before);
    // With the root path fit (the default) the pelvis is on the path over the ground, frame 0
    // (at the origin, as the path is) included; only the root moved.
    request.fitTrajectory = true;
    const auto fitted = Generator::load(o.out / "model")->generate(request);
    for (int t = 0; t < fitted[0].joints.frames; ++t) {
        const glm::vec3 d = fitted[0].joints.at(t, 0) - path.positions[size_t(t)];
        ASSERT_LT(std::hypot(d.x, d.z), 1e-4) << "frame " << t;
    }
    for (int t = 0; t < fitted[0].features.frames; ++t)
        for (int c = columns::kJointRotations; c < columns::kJointVelocities; ++c)
            ASSERT_EQ(fitted[0].features.frame(t)[c], trained[0].features.frame(t)[c]);

    // `come generate --trajectory`: the same path as a keyframe file gives the same clip as the
    // C++ API; a broken file is refused with its field named and nothing written.
    const std::string come = comeBinary();
    if (!fs::exists(come)) FAIL() << come << " not found";
    const fs::path out = *dir_ / "cli_control";
    fs::create_directories(out);
    TrajectoryConstraint constraint;
    constraint.frames = 64;
    for (int t = 0; t < 64; ++t) {
        for (int k = 0; k < 3; ++k) constraint.xyz.push_back(path.positions[size_t(t)][k]);
        constraint.mask.push_back(1);
    }
    writeTrajectory(out / "path.json", constraint, TrajectoryLayout::kFrames);
    const std::string base = come + " generate --model " + (o.out / "model").string() +
                             " --prompt \"the original clip\" --seconds 3.2 --steps 8 --seed 9" +
                             " --guidance 0";  // as the requests above
    const std::string fitOff = " --fit-trajectory 0";
    const std::string ok = base + " --trajectory " + (out / "path.json").string() + " --out " +
                           (out / "clip.npy").string() + " > " + (out / "log.txt").string() +
                           " 2>&1";
    ASSERT_EQ(std::system(ok.c_str()), 0) << readFileLimited(out / "log.txt", 1 << 20);
    EXPECT_LT(maxDifference(readFeatureClip(out / "clip.npy").values, fitted[0].features.values),
              1e-4f);
    const std::string unfitted = base + fitOff + " --trajectory " + (out / "path.json").string() +
                                 " --out " + (out / "free.npy").string() + " > " +
                                 (out / "log.txt").string() + " 2>&1";
    ASSERT_EQ(std::system(unfitted.c_str()), 0) << readFileLimited(out / "log.txt", 1 << 20);
    EXPECT_LT(maxDifference(readFeatureClip(out / "free.npy").values, trained[0].features.values),
              1e-4f);
    writeText(out / "bad.json", R"({"fps": 20, "keyframes": [{"t": 1.0, "x": 0, "y": 0.9, "z": 0},)"
                                R"( {"t": 0.5, "x": 0, "y": 0.9, "z": 1}]})");
    const std::string bad = base + " --trajectory " + (out / "bad.json").string() + " --out " +
                            (out / "bad.npy").string() + " > " + (out / "bad.txt").string() +
                            " 2>&1";
    EXPECT_NE(std::system(bad.c_str()), 0);
    EXPECT_NE(readFileLimited(out / "bad.txt", 1 << 20).find("keyframes[1].t"), std::string::npos)
        << readFileLimited(out / "bad.txt", 1 << 20);
    EXPECT_FALSE(fs::exists(out / "bad.npy"));

    // `come generate --targets`: a wrist target gives the C++ API's clip; a file naming a joint
    // past the clip is refused with its field named and nothing written.
    writeText(out / "targets.json", R"({"fps": 20, "targets": [{"t": 1.5, "joint": "r_wrist",)"
                                    R"( "position": [0.2, 1.7, 0.3], "weight": 2}]})");
    GenerationRequest reach = request;
    reach.trajectory.reset();
    reach.guidance = 1.0f;
    reach.targets = readJointTargets(out / "targets.json", 64);
    const auto reached = Generator::load(o.out / "model")->generate(reach);
    const std::string targeted = come + " generate --model " + (o.out / "model").string() +
                                 " --prompt \"the original clip\" --seconds 3.2 --steps 8 "
                                 "--seed 9 --targets " +
                                 (out / "targets.json").string() + " --out " +
                                 (out / "reach.npy").string() + " > " + (out / "log.txt").string() +
                                 " 2>&1";
    ASSERT_EQ(std::system(targeted.c_str()), 0) << readFileLimited(out / "log.txt", 1 << 20);
    EXPECT_LT(maxDifference(readFeatureClip(out / "reach.npy").values, reached[0].features.values),
              1e-4f);
    writeText(out / "late.json", R"({"fps": 20, "targets": [{"t": 5.0, "joint": "l_foot",)"
                                 R"( "position": [0, 0, 0]}]})");
    const std::string late =
        come + " generate --model " + (o.out / "model").string() +
        " --prompt \"the original clip\" --seconds 3.2 --targets " + (out / "late.json").string() +
        " --out " + (out / "late.npy").string() + " > " + (out / "late.txt").string() + " 2>&1";
    EXPECT_NE(std::system(late.c_str()), 0);
    EXPECT_NE(readFileLimited(out / "late.txt", 1 << 20).find("targets[0].t"), std::string::npos)
        << readFileLimited(out / "late.txt", 1 << 20);
    EXPECT_FALSE(fs::exists(out / "late.npy"));

    // `come generate --heading 90`: the features are those of --heading 0 (without a path or
    // targets nothing is turned into the clip's frame), the --joints turned a quarter (+Z to
    // +X), and the log says how to turn the features on export; anything but auto or degrees
    // within one turn is refused, nothing written.
    const auto headed = [&](const char* degrees, const std::string& name) {
        const std::string run = come + " generate --model " + (o.out / "model").string() +
                                " --prompt \"the original clip\" --seconds 3.2 --steps 8 " +
                                "--seed 9 --heading " + degrees + " --out " +
                                (out / (name + ".npy")).string() + " --joints " +
                                (out / (name + "_joints.npy")).string() + " > " +
                                (out / (name + ".txt")).string() + " 2>&1";
        EXPECT_EQ(std::system(run.c_str()), 0) << readFileLimited(out / (name + ".txt"), 1 << 20);
    };
    headed("0", "facing");
    headed("90", "turned");
    EXPECT_EQ(readFeatureClip(out / "turned.npy").values,
              readFeatureClip(out / "facing.npy").values);
    const JointClip facingJoints = readJointClip(out / "facing_joints.npy");
    const JointClip turnedJoints = readJointClip(out / "turned_joints.npy");
    ASSERT_EQ(turnedJoints.positions.size(), facingJoints.positions.size());
    float off = 0.0f;
    for (size_t i = 0; i < turnedJoints.positions.size(); ++i) {
        const glm::vec3 a = facingJoints.positions[i], b = turnedJoints.positions[i];
        off = std::max({off, std::abs(b.x - a.z), std::abs(b.y - a.y), std::abs(b.z + a.x)});
    }
    EXPECT_LT(off, 1e-4f);
    EXPECT_NE(readFileLimited(out / "turned.txt", 1 << 20).find("come export --heading 90.0"),
              std::string::npos)
        << readFileLimited(out / "turned.txt", 1 << 20);
    EXPECT_EQ(readFileLimited(out / "facing.txt", 1 << 20).find("start heading"),
              std::string::npos);
    for (const char* bad : {"sideways", "400"}) {
        const std::string refused = come + " generate --model " + (o.out / "model").string() +
                                    " --prompt \"the original clip\" --seconds 3.2 --heading " +
                                    bad + " --out " + (out / "refused.npy").string() + " > " +
                                    (out / "refused.txt").string() + " 2>&1";
        EXPECT_NE(std::system(refused.c_str()), 0) << bad;
        EXPECT_NE(readFileLimited(out / "refused.txt", 1 << 20).find("--heading"),
                  std::string::npos)
            << readFileLimited(out / "refused.txt", 1 << 20);
        EXPECT_FALSE(fs::exists(out / "refused.npy"));
    }
}

namespace {

// The fixture's clips with their captions exchanged (A is "the mirrored clip"), with their own
// Mean/Std (not the model's) and a test split: what a fine-tune must learn the reverse of.
fs::path makeSwappedDataset(const fs::path& data, const fs::path& dir) {
    fs::create_directories(dir / "new_joint_vecs");
    fs::create_directories(dir / "texts");
    for (const char* id : {"A", "B"})
        fs::copy_file(data / "new_joint_vecs" / (std::string(id) + ".npy"),
                      dir / "new_joint_vecs" / (std::string(id) + ".npy"),
                      fs::copy_options::overwrite_existing);
    writeText(dir / "texts" / "A.txt", captionLine(kMirrored));
    writeText(dir / "texts" / "B.txt", captionLine(kOriginal));
    writeText(dir / "train.txt", "A\nB\n");
    writeText(dir / "test.txt", "A\nB\n");
    const FeatureClip a = readFeatureClip(dir / "new_joint_vecs/A.npy");
    const FeatureClip b = readFeatureClip(dir / "new_joint_vecs/B.npy");
    saveNormalizationStats(computeNormalizationStats({&a, &b}), dir);
    return dir;
}

std::string fileBytes(const fs::path& path) {
    return readFileLimited(path, 256 << 20);
}

// Of 8 samples of each caption (16 clips), how many are nearer (best-matching window) to the
// clip the caption does not name in the fixture's data: the swapped reading.
int swappedSamples(const Generator& generator, const fs::path& data) {
    int swapped = 0;
    for (const auto& clip : sampleDistances(generator, data, 8))
        swapped += (clip.toA < clip.toB) == (clip.prompt == kMirrored);
    return swapped;
}

}  // namespace

// `come train finetune`: the model learns the swapped captions from its own weights; its
// MoCMAE, text encoder, statistics and ControlNet stay byte for byte; the run stops and resumes
// exactly where it was; the held-out report measures the base and the fine-tune on the same
// draws and refuses R-precision where the evaluator does not know the captions.
TEST_F(Pipeline, FineTuneTeachesSwappedCaptionsAndKeepsTheRest) {
    const std::string come = comeBinary();
    if (!fs::exists(come)) FAIL() << come << " not found";
    // A base model with a ControlNet (one step at a negligible rate: the trunk's copy).
    auto control = stages::ControlNetStageConfig::byName("tiny");
    control.train.progress = false;
    control.train.threads = 1;  // ctest runs two test processes at once on 2 cores
    control.train.steps = 1;
    control.train.lr = 1e-12;
    stages::StageOptions o;
    o.data = *dir_ / "data";
    o.out = *dir_ / "ft_base";
    stages::trainControlNet(control, *dir_ / "ccdit" / "model", o);
    const fs::path base = *dir_ / "ft_base" / "model";
    const fs::path data = makeSwappedDataset(*dir_ / "data", *dir_ / "ft_data");
    const fs::path run = *dir_ / "ft_run";
    writeText(*dir_ / "ft.json",
              R"({"ccdit": {"base": "tiny", "train": {"steps": 1000, "progress": false}}})");
    const std::string cmd =
        come + " train finetune --model " + base.string() + " --data " + data.string() + " --out " +
        run.string() + " --config " + (*dir_ / "ft.json").string() + " --threads 1 --evaluator " +
        (test::sourceDir() / "assets/evaluator").string() + " --repeats 1 --sample-steps 4";
    const std::string log = (*dir_ / "ft_log.txt").string();
    // Interrupted after 300 steps: no model yet.
    ASSERT_EQ(std::system((cmd + " --max-steps-this-run 300 > " + log + " 2>&1").c_str()), 0)
        << readFileLimited(log, 1 << 20);
    EXPECT_NE(readFileLimited(log, 1 << 20).find("stopped early"), std::string::npos);
    EXPECT_FALSE(fs::exists(run / "model"));
    // Started again without --resume: refused, nothing changed.
    EXPECT_NE(std::system((cmd + " > " + log + " 2>&1").c_str()), 0);
    EXPECT_NE(readFileLimited(log, 1 << 20).find("--resume"), std::string::npos);
    ASSERT_EQ(std::system((cmd + " --resume > " + log + " 2>&1").c_str()), 0)
        << readFileLimited(log, 1 << 20);

    const auto tuned = Generator::load(run / "model");
    const int before = swappedSamples(*Generator::load(base), *dir_ / "data");
    const int after = swappedSamples(*tuned, *dir_ / "data");
    std::printf("samples showing the other caption's clip: base %d of 16, fine-tuned %d of 16\n",
                before, after);
    EXPECT_LE(before, 4);
    EXPECT_GE(after, 12);
    for (const char* f : {"mocmae.safetensors", "controlnet.safetensors",
                          "text_encoder.safetensors", "vocabulary.json", "Mean.npy", "Std.npy"})
        EXPECT_EQ(fileBytes(run / "model" / f), fileBytes(base / f)) << f;
    EXPECT_NE(fileBytes(run / "model" / "ccdit.safetensors"),
              fileBytes(base / "ccdit.safetensors"));
    EXPECT_TRUE(tuned->hasControlNet());
    // One resumed run: the log continues from step 300 to 1000 without a second start.
    const auto records = train::readTrainingLog(run / "ccdit" / "log.jsonl");
    ASSERT_FALSE(records.empty());
    EXPECT_EQ(records.back().step, 1000);
    for (size_t i = 1; i < records.size(); ++i) EXPECT_GT(records[i].step, records[i - 1].step);

    const auto report = nlohmann::json::parse(readFileLimited(run / "report.json", 1 << 20));
    const double lossBefore = report["diffusion_loss"]["base"]["loss"].get<double>();
    const double lossAfter = report["diffusion_loss"]["fine_tuned"]["loss"].get<double>();
    std::printf("held-out diffusion loss %.4f -> %.4f\n", lossBefore, lossAfter);
    EXPECT_LT(lossAfter, 0.5 * lossBefore);
    // The shipped evaluator does not know "original" or "mirrored": no R-precision, a reason.
    EXPECT_LT(report["evaluator_known_words"].get<double>(), 0.9);
    EXPECT_FALSE(report.contains("t2m"));
    const std::string card = readFileLimited(run / "model" / "MODEL_CARD.md", 1 << 20);
    EXPECT_NE(card.find("## Fine-tune"), std::string::npos);
    EXPECT_NE(card.find("come train evaluator"), std::string::npos) << card;
    EXPECT_EQ(card.find(fs::absolute(*dir_).string()), std::string::npos)
        << "the card names the machine's folder";

    // A model without a ControlNet cannot have one refreshed; the plan is refused before training.
    stages::FinetunePlan plan;
    plan.model = *dir_ / "ccdit" / "model";
    plan.data = data;
    plan.out = *dir_ / "ft_refused";
    plan.controlnet = stages::ControlNetPolicy::Refresh;
    EXPECT_THROW(stages::runFinetune(plan), std::runtime_error);
    EXPECT_FALSE(fs::exists(plan.out));
}

// `come train lcm`: the student ships beside the teacher in a copy of the model and tells the
// captions apart in two steps (what distillation gains is measured on the shipped model:
// DefaultModel.DistilledStudentBeatsTheTeachersCopyInTwoSteps).
TEST_F(Pipeline, DistilledStudentShipsBesideTheTeacherAndKnowsEachCaptionInTwoSteps) {
    const fs::path base = *dir_ / "ccdit" / "model";
    auto config = stages::LcmStageConfig::byName("tiny");
    config.train.progress = false;
    config.train.threads = 1;  // ctest runs two test processes at once on 2 cores
    config.train.steps = 40;
    stages::StageOptions o;
    o.data = *dir_ / "data";
    o.out = *dir_ / "lcm";
    stages::distillStudent(config, base, o);
    const fs::path model = *dir_ / "lcm" / "model";

    const auto generator = Generator::load(model);
    const auto student = generator->student();
    ASSERT_TRUE(student.has_value());
    EXPECT_EQ(student->defaultSteps, 2);
    EXPECT_EQ(student->maxSteps, 10);
    EXPECT_EQ(student->guidanceMin, 1.0f);
    EXPECT_EQ(student->guidanceMax, 5.0f);
    expectEachCaptionsOwnClip(*generator, *dir_ / "data", SamplerChoice::kLcm, 2);
    for (const char* f : {"mocmae.safetensors", "ccdit.safetensors", "text_encoder.safetensors",
                          "vocabulary.json", "Mean.npy", "Std.npy"})
        EXPECT_EQ(fileBytes(model / f), fileBytes(base / f)) << f;
    const std::string card = fileBytes(model / "MODEL_CARD.md");
    EXPECT_EQ(card.rfind(fileBytes(base / "MODEL_CARD.md"), 0), 0u) << "the base card is kept";
    EXPECT_NE(card.find("## Distilled student"), std::string::npos) << card;
    EXPECT_NE(card.find("40 steps of 4 clips, CFG scales 1.0 to 5.0"), std::string::npos) << card;

    GenerationRequest request;
    request.prompts = {kOriginal};
    request.seconds = 2.4f;
    request.sampler = SamplerChoice::kLcm;
    request.steps = 11;  // past the grid of 10
    EXPECT_THROW(generator->generate(request), std::invalid_argument);
    request.steps = 2;
    EXPECT_THROW(Generator::load(base)->generate(request), UnsupportedRequest);
    // A model is distilled once.
    o.out = *dir_ / "lcm_again";
    EXPECT_THROW(stages::distillStudent(config, model, o), std::runtime_error);
}
