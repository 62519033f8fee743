#pragma once
// Random-number state that checkpoints carry so that a resumed run draws the same numbers: the
// LibTorch CPU generator (dropout, torch::randn without an explicit generator) and std::mt19937
// (data sampling), both as text for the checkpoint's JSON.
#include <cstdint>
#include <random>
#include <string>

#include <torch/torch.h>

namespace come::train {

// The default CPU generator's state as lowercase hex, and back (validated: length and digits).
std::string torchCpuRngState();
void setTorchCpuRngState(const std::string& hex, const std::string& source);

// std::mt19937's textual state (its operator<<), and back; malformed text is an error naming
// `source`.
std::string mt19937State(const std::mt19937& rng);
void setMt19937State(std::mt19937& rng, const std::string& text, const std::string& source);

// A 64-bit seed mixed from several values (SplitMix64 finaliser), for per-step and per-sample
// generators that must not depend on how the batch is split across processes.
uint64_t mixSeed(uint64_t a, uint64_t b, uint64_t c = 0);

// A LibTorch CPU generator seeded with `seed`.
torch::Generator makeCpuGenerator(uint64_t seed);

}  // namespace come::train
