#include "train/rng_state.hpp"

#include <ATen/CPUGeneratorImpl.h>

#include <sstream>
#include <stdexcept>

namespace come::train {

namespace {
constexpr size_t kMaxGeneratorStateBytes = 1 << 20;  // the CPU generator state is ~5 KB
}

std::string torchCpuRngState() {
    auto gen = at::detail::getDefaultCPUGenerator();
    torch::Tensor state;
    {
        std::lock_guard<std::mutex> lock(gen.mutex());
        state = gen.get_state();
    }
    state = state.contiguous();
    const auto* bytes = state.data_ptr<uint8_t>();
    static const char* digits = "0123456789abcdef";
    std::string hex;
    hex.reserve(static_cast<size_t>(state.numel()) * 2);
    for (int64_t i = 0; i < state.numel(); ++i) {
        hex.push_back(digits[bytes[i] >> 4]);
        hex.push_back(digits[bytes[i] & 15]);
    }
    return hex;
}

void setTorchCpuRngState(const std::string& hex, const std::string& source) {
    if (hex.empty() || hex.size() % 2 != 0 || hex.size() / 2 > kMaxGeneratorStateBytes)
        throw std::runtime_error(source + ": torch_rng has a bad length (" +
                                 std::to_string(hex.size()) + " hex digits)");
    auto nibble = [&](char c) -> int {
        if (c >= '0' && c <= '9') return c - '0';
        if (c >= 'a' && c <= 'f') return c - 'a' + 10;
        throw std::runtime_error(source + ": torch_rng is not lowercase hex");
    };
    auto state = torch::empty({static_cast<int64_t>(hex.size() / 2)}, torch::kUInt8);
    auto* bytes = state.data_ptr<uint8_t>();
    for (size_t i = 0; i < hex.size() / 2; ++i)
        bytes[i] = static_cast<uint8_t>(nibble(hex[2 * i]) * 16 + nibble(hex[2 * i + 1]));
    auto gen = at::detail::getDefaultCPUGenerator();
    std::lock_guard<std::mutex> lock(gen.mutex());
    try {
        gen.set_state(state);
    } catch (const c10::Error& e) {
        throw std::runtime_error(source +
                                 ": torch_rng rejected by LibTorch: " + e.what_without_backtrace());
    }
}

std::string mt19937State(const std::mt19937& rng) {
    std::ostringstream os;
    os << rng;
    return os.str();
}

void setMt19937State(std::mt19937& rng, const std::string& text, const std::string& source) {
    if (text.size() > 64 * 1024) throw std::runtime_error(source + ": sampler state too long");
    std::istringstream in(text);
    std::mt19937 parsed;
    in >> parsed;
    if (in.fail()) throw std::runtime_error(source + ": sampler state is not an mt19937 state");
    in >> std::ws;
    if (!in.eof()) throw std::runtime_error(source + ": trailing text after the sampler state");
    rng = parsed;
}

uint64_t mixSeed(uint64_t a, uint64_t b, uint64_t c) {
    auto mix = [](uint64_t z) {
        z += 0x9e3779b97f4a7c15ull;
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
        return z ^ (z >> 31);
    };
    return mix(mix(mix(a) ^ b) ^ c);
}

torch::Generator makeCpuGenerator(uint64_t seed) {
    return at::detail::createCPUGenerator(seed);
}

}  // namespace come::train
