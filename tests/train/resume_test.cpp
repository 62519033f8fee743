// Exact resume: N steps straight vs N/2, a clean stop with a checkpoint, and a resume for the
// other N/2 give bit-identical weights, EMA, optimizer state and log.
#include <gtest/gtest.h>

#include "support/shared_dir.hpp"
#include "tiny_task.hpp"
#include "train/checkpoint.hpp"
#include "train/optimizer_state.hpp"

using namespace come::train;
namespace fs = std::filesystem;

namespace {

TrainConfig tinyConfig() {
    TrainConfig c;
    c.steps = 40;
    c.batchSize = 16;
    c.lr = 3e-3;
    c.warmupSteps = 5;
    c.logEvery = 3;  // deliberately not a divisor of the stop step: the log window is resumed
    c.valEvery = 10;
    c.checkpointEvery = 7;
    c.keepCheckpoints = 2;
    c.emaDecay = 0.9;
    c.clipGradNorm = 0.5;  // small enough to clip on some steps
    c.threads = 1;
    c.progress = false;
    return c;
}

void expectSameTensors(const come::NamedTensors& a, const come::NamedTensors& b, const char* what) {
    ASSERT_EQ(a.size(), b.size()) << what;
    for (size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i].first, b[i].first) << what;
        EXPECT_TRUE(torch::equal(a[i].second, b[i].second)) << what << " " << a[i].first;
    }
}

}  // namespace

TEST(Resume, ContinuesBitExactly) {
    const auto dir = come::test::scratchDir("train_resume");
    const auto config = tinyConfig();

    come::test::TinyTask straight(32, 0.1);
    Trainer a(config, *straight.net, dir / "straight");
    straight.attach(a);
    const auto ra = a.run();
    EXPECT_EQ(ra.endStep, 40);
    EXPECT_FALSE(ra.stoppedEarly);

    std::vector<double> clipped;
    {
        come::test::TinyTask first(32, 0.1);
        Trainer b(config, *first.net, dir / "resumed");
        first.attach(b);
        const auto rb = b.run({false, 20});
        EXPECT_EQ(rb.endStep, 20);
        EXPECT_TRUE(rb.stoppedEarly);
    }
    // A fresh process image: new model (different init), new trainer, state from disk only.
    come::test::TinyTask second(32, 0.1, /*seed=*/99);
    Trainer c(config, *second.net, dir / "resumed");
    second.attach(c);
    const auto rc = c.run({true, -1});
    EXPECT_EQ(rc.startStep, 20);
    EXPECT_EQ(rc.endStep, 40);

    expectSameTensors(a.modelTensors(false), c.modelTensors(false), "weights");
    expectSameTensors(a.ema()->shadow(), c.ema()->shadow(), "ema");
    const auto sa = exportAdamWState(a.optimizer(), trainableParameters(*straight.net));
    const auto sc = exportAdamWState(c.optimizer(), trainableParameters(*second.net));
    expectSameTensors(sa.tensors, sc.tensors, "adamw");
    EXPECT_EQ(sa.steps, sc.steps);

    // The logs agree record for record (timings aside).
    const auto la = readTrainingLog(dir / "straight" / "log.jsonl");
    const auto lc = readTrainingLog(dir / "resumed" / "log.jsonl");
    ASSERT_EQ(la.size(), lc.size());
    for (size_t i = 0; i < la.size(); ++i) {
        EXPECT_EQ(la[i].step, lc[i].step);
        EXPECT_EQ(la[i].lr, lc[i].lr);
        EXPECT_EQ(la[i].train, lc[i].train) << "step " << la[i].step;
        EXPECT_EQ(la[i].val, lc[i].val) << "step " << la[i].step;
        EXPECT_EQ(la[i].gradNorm, lc[i].gradNorm);
    }
    EXPECT_EQ(la.back().step, 40);
    EXPECT_FALSE(la.back().val.empty());
    // Training did something: the loss fell.
    EXPECT_LT(la.back().train.at("loss"), 0.7 * la.front().train.at("loss"));
    EXPECT_TRUE(fs::exists(dir / "resumed" / "loss.png"));
    EXPECT_TRUE(fs::exists(dir / "resumed" / "config.json"));
    // keep_checkpoints = 2: the final one and one before it.
    const auto kept = CheckpointStore(dir / "resumed" / "checkpoints", 2).list();
    ASSERT_EQ(kept.size(), 2u);
    EXPECT_EQ(kept.back().first, 40);
}

TEST(Resume, RefusesToOverwriteOrToChangeTheRun) {
    const auto dir = come::test::scratchDir("train_resume_guard");
    auto config = tinyConfig();
    config.steps = 6;
    {
        come::test::TinyTask task(8, 0.0);
        Trainer t(config, *task.net, dir);
        task.attach(t);
        t.run();
    }
    come::test::TinyTask task(8, 0.0);
    {
        Trainer t(config, *task.net, dir);
        task.attach(t);
        EXPECT_THROW(t.run(), std::runtime_error);  // checkpoints exist, no --resume
    }
    auto changed = config;
    changed.lr = 1e-2;
    Trainer t(changed, *task.net, dir);
    task.attach(t);
    try {
        t.run({true, -1});
        ADD_FAILURE() << "resume with a changed lr was accepted";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("lr"), std::string::npos) << e.what();
    }
}

TEST(Resume, ResumingAFinishedRunDoesNothing) {
    const auto dir = come::test::scratchDir("train_resume_done");
    auto config = tinyConfig();
    config.steps = 4;
    come::test::TinyTask task(8, 0.0);
    Trainer t(config, *task.net, dir);
    task.attach(t);
    t.run();
    const auto before = t.modelTensors(false);
    std::vector<torch::Tensor> copies;
    for (const auto& [n, v] : before) copies.push_back(v.clone());
    come::test::TinyTask again(8, 0.0, 5);
    Trainer u(config, *again.net, dir);
    again.attach(u);
    const auto r = u.run({true, -1});
    EXPECT_EQ(r.startStep, 4);
    EXPECT_EQ(r.endStep, 4);
    const auto after = u.modelTensors(false);
    for (size_t i = 0; i < copies.size(); ++i)
        EXPECT_TRUE(torch::equal(copies[i], after[i].second));
}

TEST(TrainConfig, JsonRoundTripAndStrictParsing) {
    auto c = tinyConfig();
    c.seed = 12345;
    c.device = "cpu";
    const auto back = TrainConfig::fromJson(c.toJson(), "cfg.json");
    EXPECT_EQ(back.toJson(), c.toJson());
    auto j = c.toJson();
    j["stpes"] = 10;
    EXPECT_THROW(TrainConfig::fromJson(j, "cfg.json"), std::runtime_error);
    j = c.toJson();
    j["steps"] = "ten";
    EXPECT_THROW(TrainConfig::fromJson(j, "cfg.json"), std::runtime_error);
    j = c.toJson();
    j["ema_decay"] = 1.0;
    EXPECT_THROW(TrainConfig::fromJson(j, "cfg.json"), std::runtime_error);
    j = c.toJson();
    j["batch_size"] = -3;
    EXPECT_THROW(TrainConfig::fromJson(j, "cfg.json"), std::runtime_error);
    j = c.toJson();
    j["steps"] = 18446744073709551615ull;
    EXPECT_THROW(TrainConfig::fromJson(j, "cfg.json"), std::runtime_error);
    const TrainConfig defaults;
    EXPECT_EQ(defaults.lr, 1e-4);          // the paper's ccDIT rate
    EXPECT_EQ(defaults.warmupSteps, 100);  // and warm-up
    EXPECT_EQ(defaults.emaDecay, 0.999);
}
