#pragma once
// A small real training problem for the generic trainer tests: an MLP regressing a smooth
// function of 8 inputs, with per-clip input noise (drawn from StepContext::sampleGenerator) and
// optional dropout, so that exact resume and data-parallel equivalence are tested on every
// source of randomness a stage trainer uses.
#include <torch/torch.h>

#include <functional>

#include "train/rng_state.hpp"
#include "train/trainer.hpp"

namespace come::test {

struct TinyNetImpl : torch::nn::Module {
    TinyNetImpl(int64_t width, double dropout)
        : in(register_module("in", torch::nn::Linear(8, width))),
          hidden(register_module("hidden", torch::nn::Linear(width, width))),
          norm(register_module("norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({width})))),
          out(register_module("out", torch::nn::Linear(width, 1))),
          drop(register_module("drop", torch::nn::Dropout(dropout))) {}
    torch::Tensor forward(torch::Tensor x) {
        x = torch::tanh(in(x));
        x = drop(x);
        x = torch::gelu(norm(hidden(x)));
        return out(x).squeeze(-1);
    }
    torch::nn::Linear in, hidden;
    torch::nn::LayerNorm norm;
    torch::nn::Linear out;
    torch::nn::Dropout drop;
};
TORCH_MODULE(TinyNet);

struct TinyTask {
    TinyNet net{nullptr};
    torch::Tensor x, y, valX, valY;

    TinyTask(int64_t width, double dropout, uint64_t seed = 7, int64_t size = 256) {
        auto gen = train::makeCpuGenerator(1234);  // the data never depends on the run's seed
        x = torch::randn({size, 8}, gen);
        y = torch::sin(x.sum(1)) + 0.5 * torch::cos(2.0 * x.select(1, 0));
        valX = torch::randn({64, 8}, gen);
        valY = torch::sin(valX.sum(1)) + 0.5 * torch::cos(2.0 * valX.select(1, 0));
        train::seedEverything(seed);
        net = TinyNet(width, dropout);
    }

    void attach(train::Trainer& trainer, std::function<void(const train::StepContext&)> hook = {}) {
        trainer.setDatasetSize(x.size(0));
        trainer.onStep([this, hook](train::StepContext& ctx) {
            if (hook) hook(ctx);
            auto index = torch::tensor(ctx.indices, torch::kLong);
            auto inputs = x.index_select(0, index);
            std::vector<torch::Tensor> noise;
            for (int64_t i = 0; i < static_cast<int64_t>(ctx.indices.size()); ++i) {
                auto g = ctx.sampleGenerator(i);
                noise.push_back(torch::randn({8}, g));
            }
            inputs = inputs + 0.05 * torch::stack(noise);
            auto pred = net->forward(inputs);
            auto mse = torch::mse_loss(pred, y.index_select(0, index));
            auto l1 = torch::l1_loss(pred, y.index_select(0, index));
            return train::Losses{{"loss", mse}, {"l1", l1.detach()}};
        });
        trainer.onValidate([this](const train::ValContext&) {
            auto pred = net->forward(valX);
            return train::Values{{"loss", torch::mse_loss(pred, valY).item<double>()}};
        });
    }
};

}  // namespace come::test
