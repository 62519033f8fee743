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

// Waits for the device's queued work (a copy of one element to the host), so times are real.
inline void synchronize(const torch::Tensor& t) {
    if (t.is_cuda()) (void)t.flatten()[0].item<float>();
}

// GFLOP/s of a square matrix product (1024 on the CPU at the current thread count, 8192 on a
// GPU) in `dtype` on `device` (best of 5).
inline double matmulGflops(const torch::Device& device = torch::kCPU,
                           torch::ScalarType dtype = torch::kFloat32) {
    const int64_t n = device.is_cuda() ? 8192 : 1024;
    const auto options = torch::TensorOptions().device(device).dtype(dtype);
    const torch::Tensor a = torch::randn({n, n}, options), b = torch::randn({n, n}, options);
    torch::Tensor c = torch::mm(a, b);
    synchronize(c);
    double best = 1e30;
    for (int i = 0; i < 5; ++i)
        best = std::min(best, seconds([&] {
                            c = torch::mm(a, b);
                            synchronize(c);
                        }));
    return 2.0 * n * n * n / best / 1e9;
}

// "--name value" from argv, or the fallback.
inline std::string option(int argc, char** argv, const std::string& name,
                          const std::string& fallback) {
    for (int i = 1; i + 1 < argc; ++i)
        if (argv[i] == "--" + name) return argv[i + 1];
    return fallback;
}

// "--name a,b,c" split at commas (or the fallback list).
inline std::vector<std::string> listOption(int argc, char** argv, const std::string& name,
                                           const std::string& fallback) {
    std::vector<std::string> out;
    const std::string list = option(argc, argv, name, fallback);
    size_t start = 0;
    while (start <= list.size()) {
        const size_t end = std::min(list.find(',', start), list.size());
        out.push_back(list.substr(start, end - start));
        start = end + 1;
    }
    return out;
}

// "--name 1,2" as integers in lo..hi (exits with a message otherwise).
inline std::vector<int> intListOption(int argc, char** argv, const std::string& name,
                                      const std::string& fallback, int lo, int hi) {
    std::vector<int> out;
    for (const std::string& item : listOption(argc, argv, name, fallback)) {
        char* end = nullptr;
        const long v = std::strtol(item.c_str(), &end, 10);
        if (item.empty() || *end != '\0' || v < lo || v > hi) {
            std::fprintf(stderr, "--%s: '%s' is not a list of counts in %d..%d\n", name.c_str(),
                         option(argc, argv, name, fallback).c_str(), lo, hi);
            std::exit(2);
        }
        out.push_back(static_cast<int>(v));
    }
    return out;
}

inline std::vector<int> threadCounts(int argc, char** argv) {
    return intListOption(argc, argv, "threads", "1,2", 1, 256);
}

}  // namespace come::bench
