#pragma once
// `--threads N` of the subcommands that run the networks: LibTorch's intra-op thread count.
#include "come/args.hpp"

namespace come::cli {

// Applies --threads (1..256) when given; without it LibTorch keeps its default (every core).
void applyThreadsOption(const Args& args);

}  // namespace come::cli
