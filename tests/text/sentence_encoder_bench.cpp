// Encode time of the sentence encoder on this CPU: one prompt at a time and a batch of 32, on
// one thread unless told otherwise. Prints milliseconds per prompt (median of the repeats).
// Usage: bench_sentence_encoder [MODEL_DIR] [THREADS]  (default assets/models/sentence-encoder, 1)
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "text/sentence_encoder.hpp"

namespace {

const std::vector<std::string> kPrompts = {
    "A person walks forward and turns left.",
    "Someone strolls and curves toward their left.",
    "A student puts up the right hand to ask a question.",
    "A man races ahead as fast as he can.",
    "a person jumps up and down",
    "The person kicks with the left leg, then spins around.",
    "a figure crouches, picks something up, and stands",
    "someone waves both hands over their head",
};

template <class F>
double medianMs(int repeats, F&& run) {
    std::vector<double> ms;
    for (int r = 0; r < repeats; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        run();
        ms.push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count());
    }
    std::sort(ms.begin(), ms.end());
    return ms[ms.size() / 2];
}

}  // namespace

int main(int argc, char** argv) try {
    const std::string dir = argc > 1 ? argv[1] : "assets/models/sentence-encoder";
    const int threads = argc > 2 ? std::atoi(argv[2]) : 1;
    torch::set_num_threads(std::max(1, threads));
    const auto encoder = come::text::SentenceEncoder::load(dir);
    encoder->encode(kPrompts);  // warm-up
    const double single = medianMs(20,
                                   [&] {
                                       for (const auto& p : kPrompts) encoder->encode({p});
                                   }) /
                          double(kPrompts.size());
    std::vector<std::string> batch;
    while (batch.size() < 32) batch.push_back(kPrompts[batch.size() % kPrompts.size()]);
    const double batched = medianMs(10, [&] { encoder->encode(batch); }) / double(batch.size());
    std::printf(
        "sentence encoder, %d thread(s): %.2f ms per prompt one at a time, %.2f ms per "
        "prompt in a batch of 32\n",
        torch::get_num_threads(), single, batched);
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "bench_sentence_encoder: %s\n", e.what());
    return 1;
}
