// Training throughput (clips per second) of the networks at each thread count: one optimiser
// step is forward, loss, backward and AdamW on a random batch of full-length (196-frame) clips,
// as the stage trainers run them (MoCMAE: both branches and its full loss; ccDIT: v-prediction
// MSE with word cross-attention). Median of several steps after warm-up.
//   bench_training_throughput [--runs 5] [--threads 1,2] [--device cpu|cuda:N]
#include "bench_common.hpp"
#include "model/ccdit.hpp"
#include "model/mocmae.hpp"
#include "model/mocmae_loss.hpp"
#include "runtime/compute_device.hpp"

namespace {

double mocmaeClipsPerSecond(const come::model::MoCmaeConfig& config, int64_t batch, int runs,
                            const torch::Device& device) {
    come::model::MoCmae net(config);
    net->to(device);
    net->train();
    torch::optim::AdamW optimizer(net->parameters(), torch::optim::AdamWOptions(1e-4));
    const auto on = torch::TensorOptions().device(device);
    const torch::Tensor x = torch::randn({batch, 196, config.inputDim}, on);
    const torch::Tensor mask = torch::ones({batch, 196}, on.dtype(torch::kBool));
    const double s = come::bench::medianSeconds(
        [&] {
            optimizer.zero_grad();
            const auto out = net->forwardTrain(x, mask);
            come::model::mocmaeLoss(config, x, mask, out).total.backward();
            optimizer.step();
            come::bench::synchronize(net->parameters().front());
        },
        runs);
    return static_cast<double>(batch) / s;
}

double ccditClipsPerSecond(const come::model::CcditConfig& config, int64_t batch, int runs,
                           const torch::Device& device) {
    come::model::Ccdit net(config);
    net->to(device);
    net->train();
    torch::optim::AdamW optimizer(net->parameters(), torch::optim::AdamWOptions(1e-4));
    const int64_t n = config.maxLatentTokens, words = 12;
    const auto on = torch::TensorOptions().device(device);
    const torch::Tensor x = torch::randn({batch, n, config.latentDim}, on);
    const torch::Tensor target = torch::randn({batch, n, config.latentDim}, on);
    const torch::Tensor t = torch::randint(0, config.numTrainTimesteps, {batch}, on);
    const torch::Tensor sentence = torch::randn({batch, config.sentenceDim}, on);
    const torch::Tensor w = torch::randn({batch, words, config.wordDim}, on);
    const torch::Tensor wordMask = torch::ones({batch, words}, on.dtype(torch::kBool));
    const torch::Tensor latentMask = torch::ones({batch, n}, on.dtype(torch::kBool));
    const double s = come::bench::medianSeconds(
        [&] {
            optimizer.zero_grad();
            const torch::Tensor v = net->forward(x, t, sentence, w, wordMask, latentMask);
            torch::mse_loss(v, target).backward();
            optimizer.step();
            come::bench::synchronize(v);
        },
        runs);
    return static_cast<double>(batch) / s;
}

}  // namespace

int main(int argc, char** argv) {
    const int runs = std::atoi(come::bench::option(argc, argv, "runs", "5").c_str());
    if (runs < 1 || runs > 1000) return std::fprintf(stderr, "--runs must be in 1..1000\n"), 2;
    const auto paper = come::model::modelConfigByName("paper");
    const auto embedded = come::model::modelConfigByName("embedded");
    torch::Device device = torch::kCPU;
    try {
        device = come::resolveDevice(come::bench::option(argc, argv, "device", "cpu"), "--device");
    } catch (const std::exception& e) {
        return std::fprintf(stderr, "%s\n", e.what()), 2;
    }
    const std::string where = come::deviceName(device);
    std::printf(
        "| network | configuration | device | batch | threads | clips/s |\n"
        "| --- | --- | --- | --- | --- | --- |\n");
    for (int t : come::bench::threadCounts(argc, argv)) {
        at::set_num_threads(t);
        auto row = [&](const char* network, const char* config, int64_t batch, double rate) {
            std::printf("| %s | %s | %s | %lld | %d | %.1f |\n", network, config, where.c_str(),
                        static_cast<long long>(batch), t, rate);
            std::fflush(stdout);
        };
        row("MoCMAE", "embedded", 16, mocmaeClipsPerSecond(embedded.mocmae, 16, runs, device));
        row("MoCMAE", "paper", 16, mocmaeClipsPerSecond(paper.mocmae, 16, runs, device));
        row("ccDIT", "embedded", 32, ccditClipsPerSecond(embedded.ccdit, 32, runs, device));
        row("ccDIT", "paper", 32, ccditClipsPerSecond(paper.ccdit, 32, runs, device));
    }
    return 0;
}
