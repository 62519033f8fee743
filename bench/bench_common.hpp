#pragma once
// Shared by the benchmarks: timing, the machine's float matrix-multiply rate, option parsing.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

#include <torch/torch.h>

namespace come::bench {

inline double seconds(const std::function<void()>& f) {
    const auto start = std::chrono::steady_clock::now();
    f();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Median of `runs` timed calls after `warmup` untimed ones.
inline double medianSeconds(const std::function<void()>& f, int runs, int warmup = 1) {
    for (int i = 0; i < warmup; ++i) f();
    std::vector<double> t;
    for (int i = 0; i < runs; ++i) t.push_back(seconds(f));
    std::sort(t.begin(), t.end());
    return t[t.size() / 2];
}

// Float32 GFLOP/s of a 1024-square matrix product at the current thread count (best of 5).
inline double matmulGflops() {
    const int64_t n = 1024;
    const torch::Tensor a = torch::randn({n, n}), b = torch::randn({n, n});
    torch::Tensor c = torch::mm(a, b);
    double best = 1e30;
    for (int i = 0; i < 5; ++i) best = std::min(best, seconds([&] { c = torch::mm(a, b); }));
    return 2.0 * n * n * n / best / 1e9;
}

// "--name value" from argv, or the fallback.
inline std::string option(int argc, char** argv, const std::string& name,
                          const std::string& fallback) {
    for (int i = 1; i + 1 < argc; ++i)
        if (argv[i] == "--" + name) return argv[i + 1];
    return fallback;
}

inline std::vector<int> threadCounts(int argc, char** argv) {
    std::vector<int> out;
    const std::string list = option(argc, argv, "threads", "1,2");
    size_t start = 0;
    while (start <= list.size()) {
        const size_t end = std::min(list.find(',', start), list.size());
        const int v = std::atoi(list.substr(start, end - start).c_str());
        if (v < 1 || v > 256) {
            std::fprintf(stderr, "--threads: '%s' is not a list of counts in 1..256\n",
                         list.c_str());
            std::exit(2);
        }
        out.push_back(v);
        start = end + 1;
    }
    return out;
}

}  // namespace come::bench
