#include <gtest/gtest.h>

#include <fstream>

#include "come/skeleton/atomic_file.hpp"
#include "support/shared_dir.hpp"
#include "train/batch_sampler.hpp"
#include "train/checkpoint.hpp"
#include "train/rng_state.hpp"

using namespace come::train;
namespace fs = std::filesystem;

namespace {

Checkpoint makeCheckpoint(int64_t step) {
    Checkpoint cp;
    cp.step = step;
    auto g = makeCpuGenerator(static_cast<uint64_t>(step));
    cp.tensorFiles["model"] = {{"layer.weight", torch::randn({4, 3}, g)},
                               {"layer.bias", torch::randn({4}, g).to(torch::kDouble)},
                               {"count", torch::tensor({step}, torch::kLong)}};
    cp.tensorFiles["ema"] = {{"layer.weight", torch::randn({4, 3}, g)}};
    cp.state = {{"note", "step " + std::to_string(step)}, {"nested", {{"x", 1.5}}}};
    return cp;
}

void expectEqual(const Checkpoint& a, const LoadedCheckpoint& b) {
    EXPECT_EQ(a.step, b.step);
    EXPECT_EQ(a.state, b.state);
    ASSERT_EQ(a.tensorFiles.size(), b.tensorFiles.size());
    for (const auto& [file, tensors] : a.tensorFiles) {
        const auto& loaded = b.tensorFiles.at(file);
        ASSERT_EQ(loaded.size(), tensors.size()) << file;
        for (const auto& [name, t] : tensors) {
            const auto& u = loaded.at(name);
            EXPECT_EQ(u.scalar_type(), t.scalar_type()) << name;
            EXPECT_TRUE(torch::equal(u, t)) << file << "/" << name;
        }
    }
}

}  // namespace

TEST(Checkpoint, RoundTripsTensorsAndState) {
    const auto dir = come::test::scratchDir("checkpoint_roundtrip");
    CheckpointStore store(dir / "checkpoints", 3);
    EXPECT_FALSE(store.latest());
    const auto cp = makeCheckpoint(42);
    const auto folder = store.save(cp);
    EXPECT_EQ(folder.filename(), "step-0000042");
    EXPECT_TRUE(fs::exists(folder / "model.safetensors"));
    EXPECT_TRUE(fs::exists(folder / "ema.safetensors"));
    EXPECT_TRUE(fs::exists(folder / "state.json"));
    auto loaded = store.loadLatest();
    ASSERT_TRUE(loaded);
    expectEqual(cp, *loaded);
}

TEST(Checkpoint, KeepsTheNewestKAndPointsAtTheLatest) {
    const auto dir = come::test::scratchDir("checkpoint_keep");
    CheckpointStore store(dir / "checkpoints", 2);
    for (int64_t s : {10, 20, 30, 40}) store.save(makeCheckpoint(s));
    const auto all = store.list();
    ASSERT_EQ(all.size(), 2u);
    EXPECT_EQ(all[0].first, 30);
    EXPECT_EQ(all[1].first, 40);
    EXPECT_EQ(store.latest()->filename(), "step-0000040");
    expectEqual(makeCheckpoint(40), *store.loadLatest());
    // Nothing but the checkpoints and the pointer is left behind.
    int entries = 0;
    for (const auto& e : fs::directory_iterator(dir / "checkpoints")) {
        (void)e;
        ++entries;
    }
    EXPECT_EQ(entries, 3);
}

TEST(Checkpoint, IgnoresLeftoversOfAKilledWriter) {
    const auto dir = come::test::scratchDir("checkpoint_leftovers");
    CheckpointStore store(dir / "checkpoints", 3);
    store.save(makeCheckpoint(1));
    // A writer killed mid-way leaves a temporary folder; one killed after its rename but before
    // the pointer update leaves a complete but unreferenced step folder.
    fs::create_directories(dir / "checkpoints" / ".tmp-step-0000002-1-2-3");
    std::ofstream(dir / "checkpoints" / ".tmp-step-0000002-1-2-3" / "model.safetensors") << "par";
    const auto orphan = makeCheckpoint(2);
    {
        CheckpointStore other(dir / "elsewhere", 3);
        fs::rename(other.save(orphan), dir / "checkpoints" / "step-0000002");
    }
    EXPECT_EQ(store.latest()->filename(), "step-0000001");  // the pointer decides
    expectEqual(makeCheckpoint(1), *store.loadLatest());
    // Saving step 2 again replaces the orphan and clears the temporary.
    auto again = makeCheckpoint(2);
    again.state["note"] = "rewritten";
    store.save(again);
    expectEqual(again, *store.loadLatest());
    EXPECT_FALSE(fs::exists(dir / "checkpoints" / ".tmp-step-0000002-1-2-3"));
}

TEST(Checkpoint, FallsBackToTheHighestFolderWithoutAPointer) {
    const auto dir = come::test::scratchDir("checkpoint_nopointer");
    CheckpointStore store(dir / "checkpoints", 3);
    store.save(makeCheckpoint(5));
    store.save(makeCheckpoint(7));
    fs::remove(dir / "checkpoints" / "latest");
    EXPECT_EQ(store.loadLatest()->step, 7);
}

TEST(Checkpoint, RejectsDamagedCheckpointsWithTheFileNamed) {
    const auto dir = come::test::scratchDir("checkpoint_damaged");
    CheckpointStore store(dir / "checkpoints", 3);
    const auto folder = store.save(makeCheckpoint(3));
    auto expectError = [&](const std::string& needle) {
        try {
            store.loadLatest();
            ADD_FAILURE() << "no error; expected one mentioning " << needle;
        } catch (const std::runtime_error& e) {
            EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
        }
    };
    std::ofstream(dir / "checkpoints" / "latest") << "../../etc\n";
    expectError("latest");
    std::ofstream(dir / "checkpoints" / "latest") << "step-0000009\n";
    expectError("does not exist");
    std::ofstream(dir / "checkpoints" / "latest") << "step-0000003\n";
    const std::string state = come::readFileLimited(folder / "state.json", 1 << 20);
    std::ofstream(folder / "state.json") << state.substr(0, state.size() / 2);
    expectError("state.json");
    std::ofstream(folder / "state.json")
        << R"({"format":"come-checkpoint","version":1,"step":4,"files":[]})";
    expectError("does not match");
    std::ofstream(folder / "state.json")
        << R"({"format":"come-checkpoint","version":1,"step":3,"files":["model","model"]})";
    expectError("twice");
    std::ofstream(folder / "state.json")
        << R"({"format":"come-checkpoint","version":1,"step":3,"files":["../x"]})";
    expectError("invalid name");
    std::ofstream(folder / "state.json") << state;
    std::ofstream(folder / "model.safetensors") << "truncated";
    expectError("model.safetensors");
}

TEST(RngState, TorchAndSamplerStatesRoundTrip) {
    torch::manual_seed(11);
    torch::randn({5});
    const auto saved = torchCpuRngState();
    const auto a = torch::randn({16});
    setTorchCpuRngState(saved, "test");
    EXPECT_TRUE(torch::equal(a, torch::randn({16})));
    EXPECT_THROW(setTorchCpuRngState("abc", "test"), std::runtime_error);
    EXPECT_THROW(setTorchCpuRngState(std::string(saved.size(), 'z'), "test"), std::runtime_error);

    BatchSampler sampler(10, 3), copy(10, 3);
    sampler.next(7);
    const auto state = sampler.state();
    const auto expected = sampler.next(25);  // crosses two epoch boundaries
    copy.setState(state, "test");
    EXPECT_EQ(copy.next(25), expected);
    BatchSampler other(11, 3);
    EXPECT_THROW(other.setState(state, "test"), std::runtime_error);
    auto broken = state;
    broken["mt19937"] = "1 2 3";
    EXPECT_THROW(copy.setState(broken, "test"), std::runtime_error);
}

TEST(BatchSampler, EachEpochVisitsEveryIndexOnce) {
    BatchSampler sampler(37, 9);
    auto first = sampler.next(37);
    auto second = sampler.next(37);
    std::sort(first.begin(), first.end());
    std::sort(second.begin(), second.end());
    for (int64_t i = 0; i < 37; ++i) {
        EXPECT_EQ(first[static_cast<size_t>(i)], i);
        EXPECT_EQ(second[static_cast<size_t>(i)], i);
    }
    EXPECT_EQ(sampler.epoch(), 1);
}
