// Crash safety: a training process that writes a checkpoint after every step is SIGKILLed at
// random moments, again and again. After every kill the latest checkpoint loads and equals the
// checkpoint an uninterrupted run wrote at that step; resuming finally ends bit-identical to
// the uninterrupted run.
#include <gtest/gtest.h>

#include <random>

#include "support/child_process.hpp"
#include "support/shared_dir.hpp"
#include "train/checkpoint.hpp"

using namespace come::train;
namespace fs = std::filesystem;

namespace {

constexpr int kSteps = 80;

std::vector<std::string> workerArgs(const fs::path& run, int keep, bool resume) {
    std::vector<std::string> args{COME_TRAIN_WORKER,
                                  "--run",
                                  run.string(),
                                  "--steps",
                                  std::to_string(kSteps),
                                  "--batch",
                                  "8",
                                  "--checkpoint-every",
                                  "1",
                                  "--keep",
                                  std::to_string(keep),
                                  "--width",
                                  "160"};
    if (resume) args.push_back("--resume");
    return args;
}

void expectEqualFiles(const std::map<std::string, torch::Tensor>& a,
                      const std::map<std::string, torch::Tensor>& b, const std::string& what) {
    ASSERT_EQ(a.size(), b.size()) << what;
    for (const auto& [name, t] : a) {
        ASSERT_TRUE(b.count(name)) << what << " " << name;
        EXPECT_TRUE(torch::equal(t, b.at(name))) << what << " " << name;
    }
}

}  // namespace

TEST(CrashSafety, SigkillDuringCheckpointWritesNeverLosesTheLatest) {
    const auto dir = come::test::scratchDir("train_crash");
    // The uninterrupted reference, keeping every checkpoint.
    const auto refStart = std::chrono::steady_clock::now();
    auto ref = come::test::spawnChild(workerArgs(dir / "reference", kSteps + 1, false));
    ASSERT_TRUE(come::test::waitForLine(ref, "ready", 60000));
    const auto trainStart = std::chrono::steady_clock::now();
    ASSERT_TRUE(come::test::exitedCleanly(come::test::waitChild(ref, 120000)));
    // Kills land within the first few steps of each restart: the delay range follows the
    // measured time per step (mostly the checkpoint write), so the test works on slow machines.
    const auto stepMicros =
        std::max<int64_t>(1000, std::chrono::duration_cast<std::chrono::microseconds>(
                                    std::chrono::steady_clock::now() - trainStart)
                                        .count() /
                                    kSteps);
    (void)refStart;
    CheckpointStore refStore(dir / "reference" / "checkpoints", kSteps + 1);
    ASSERT_EQ(refStore.list().size(), static_cast<size_t>(kSteps));

    const auto run = dir / "killed";
    CheckpointStore store(run / "checkpoints", 3);
    std::mt19937 rng(20240521);
    int kills = 0, midWrite = 0;
    int64_t lastStep = -1;
    const auto start = std::chrono::steady_clock::now();
    while (kills < 30 && std::chrono::steady_clock::now() - start < std::chrono::seconds(15)) {
        auto child = come::test::spawnChild(workerArgs(run, 3, true));
        ASSERT_GT(child.pid, 0);
        const bool ready = come::test::waitForLine(child, "ready", 30000);
        if (ready) {
            std::this_thread::sleep_for(std::chrono::microseconds(
                static_cast<int64_t>(rng() % static_cast<uint32_t>(3 * stepMicros))));
            ::kill(child.pid, SIGKILL);
        }
        const int status = come::test::waitChild(child, 30000);
        if (!ready || !WIFSIGNALED(status)) break;  // it finished before the kill
        ++kills;
        // Evidence that the kill landed inside a checkpoint write.
        // (A kill before the run created its checkpoint folder leaves nothing to look at.)
        std::error_code noFolder;
        for (const auto& e : fs::directory_iterator(run / "checkpoints", noFolder))
            if (e.path().filename().string().rfind(".tmp-", 0) == 0) {
                ++midWrite;
                break;
            }
        std::optional<LoadedCheckpoint> latest;
        ASSERT_NO_THROW(latest = store.loadLatest()) << "after kill " << kills;
        if (!latest) continue;  // killed before the first checkpoint completed
        ASSERT_GE(latest->step, lastStep) << "the latest checkpoint went backwards";
        lastStep = latest->step;
        const auto expected =
            CheckpointStore::load(refStore.dir() / CheckpointStore::folderName(latest->step));
        for (const auto& file : {"model", "ema", "optimizer"})
            expectEqualFiles(latest->tensorFiles.at(file), expected.tensorFiles.at(file),
                             "step " + std::to_string(latest->step) + " " + file);
        EXPECT_EQ(latest->state["optimizer_steps"], expected.state["optimizer_steps"]);
        EXPECT_EQ(latest->state["sampler"], expected.state["sampler"]);
        // Every checkpoint folder present is complete, not only the latest.
        for (const auto& [step, folder] : store.list())
            ASSERT_NO_THROW(CheckpointStore::load(folder));
    }
    std::printf(
        "[ crash    ] %d kills, %d inside a checkpoint write, reached step %lld of %d, "
        "%.1f ms per step\n",
        kills, midWrite, static_cast<long long>(lastStep), kSteps, stepMicros / 1000.0);
    EXPECT_GE(kills, 3);
    EXPECT_GE(lastStep, 1);  // some kills came after completed checkpoints
    EXPECT_GE(midWrite, 1);  // most of each step's time is the checkpoint write

    auto finish = come::test::spawnChild(workerArgs(run, 3, true));
    ASSERT_TRUE(come::test::exitedCleanly(come::test::waitChild(finish, 120000)));
    expectEqualFiles(come::loadTensors(run / "final-rank0.safetensors", false),
                     come::loadTensors(dir / "reference" / "final-rank0.safetensors", false),
                     "final weights");
}
