// Data-parallel training: two processes on 127.0.0.1 (Gloo) with global batch B end with
// identical weights, and their loss curve matches one process with batch B.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <gtest/gtest.h>

#include <cmath>

#include "support/child_process.hpp"
#include "support/shared_dir.hpp"
#include "tensor/safetensors_torch.hpp"
#include "train/distributed.hpp"
#include "train/training_log.hpp"

namespace fs = std::filesystem;

namespace {

int freePort() {
    const int s = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    addr.sin_port = 0;
    ::bind(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
    socklen_t len = sizeof addr;
    ::getsockname(s, reinterpret_cast<sockaddr*>(&addr), &len);
    const int port = ntohs(addr.sin_port);
    ::close(s);
    return port;
}

std::vector<std::string> args(const fs::path& run) {
    return {COME_TRAIN_WORKER,    "--run", run.string(), "--steps", "30", "--batch", "16",
            "--checkpoint-every", "10",    "--width",    "32"};
}

}  // namespace

TEST(Distributed, EnvironmentParsing) {
    ::unsetenv("RANK");
    ::unsetenv("WORLD_SIZE");
    auto env = come::train::DistributedEnv::fromEnvironment();
    EXPECT_FALSE(env.enabled());
    ::setenv("RANK", "2", 1);
    ::setenv("WORLD_SIZE", "2", 1);
    EXPECT_THROW(come::train::DistributedEnv::fromEnvironment(), std::runtime_error);
    ::setenv("RANK", "1", 1);
    ::unsetenv("MASTER_ADDR");
    EXPECT_THROW(come::train::DistributedEnv::fromEnvironment(), std::runtime_error);
    ::setenv("MASTER_ADDR", "127.0.0.1", 1);
    ::setenv("MASTER_PORT", "70000", 1);
    EXPECT_THROW(come::train::DistributedEnv::fromEnvironment(), std::runtime_error);
    ::setenv("MASTER_PORT", "29511", 1);
    env = come::train::DistributedEnv::fromEnvironment();
    EXPECT_EQ(env.rank, 1);
    EXPECT_EQ(env.worldSize, 2);
    EXPECT_EQ(env.masterPort, 29511);
    for (const char* v : {"RANK", "WORLD_SIZE", "MASTER_ADDR", "MASTER_PORT"}) ::unsetenv(v);
}

TEST(Distributed, TwoProcessesEqualOneWithTheSameGlobalBatch) {
    if (!come::train::hasDistributedBackend("gloo"))
        GTEST_SKIP() << "this build has no Gloo backend (install libgloo-dev and reconfigure)";
    const auto dir = come::test::scratchDir("train_distributed");
    const int port = freePort();
    std::vector<come::test::Child> ranks;
    for (int r = 0; r < 2; ++r)
        ranks.push_back(come::test::spawnChild(
            args(dir / "two"),
            {"RANK=" + std::to_string(r), "LOCAL_RANK=" + std::to_string(r), "WORLD_SIZE=2",
             "MASTER_ADDR=127.0.0.1", "MASTER_PORT=" + std::to_string(port)}));
    auto single = come::test::spawnChild(args(dir / "one"));
    for (auto& child : ranks)
        ASSERT_TRUE(come::test::exitedCleanly(come::test::waitChild(child, 50000)));
    ASSERT_TRUE(come::test::exitedCleanly(come::test::waitChild(single, 50000)));

    // Both ranks applied the same averaged gradients to the same broadcast weights.
    const auto w0 = come::loadTensors(dir / "two" / "final-rank0.safetensors", false);
    const auto w1 = come::loadTensors(dir / "two" / "final-rank1.safetensors", false);
    const auto w = come::loadTensors(dir / "one" / "final-rank0.safetensors", false);
    ASSERT_EQ(w0.size(), w.size());
    double maxWeightDiff = 0.0;
    for (const auto& [name, t] : w0) {
        EXPECT_TRUE(torch::equal(t, w1.at(name))) << name;
        maxWeightDiff = std::max(maxWeightDiff, (t - w.at(name)).abs().max().item<double>());
    }
    // One process with the whole batch: the same clips, the same per-clip noise; only the float
    // summation order differs (two half-batch means averaged vs one mean, gradients summed in
    // two parts), about 1e-7 relative per step, which Adam carries along for 30 steps.
    const auto two = come::train::readTrainingLog(dir / "two" / "log.jsonl");
    const auto one = come::train::readTrainingLog(dir / "one" / "log.jsonl");
    ASSERT_EQ(two.size(), 30u);
    ASSERT_EQ(one.size(), 30u);
    double maxLossRel = 0.0;
    for (size_t i = 0; i < one.size(); ++i) {
        const double a = two[i].train.at("loss"), b = one[i].train.at("loss");
        maxLossRel = std::max(maxLossRel, std::fabs(a - b) / std::max(std::fabs(b), 1e-12));
    }
    std::printf("[ dist     ] max loss rel. difference %.3g, max weight difference %.3g\n",
                maxLossRel, maxWeightDiff);
    EXPECT_LT(maxLossRel, 1e-4);
    EXPECT_LT(maxWeightDiff, 1e-4);
    // And training did happen.
    EXPECT_LT(one.back().train.at("loss"), one.front().train.at("loss"));
}
