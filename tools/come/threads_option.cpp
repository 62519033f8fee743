#include "come/threads_option.hpp"

#include <torch/torch.h>

namespace come::cli {

void applyThreadsOption(const Args& args) {
    if (!args.has("threads")) return;
    const int64_t threads = args.integer("threads");
    if (threads < 1 || threads > 256) throw UsageError("--threads must be 1..256");
    torch::set_num_threads(static_cast<int>(threads));
}

}  // namespace come::cli
