#include "train/batch_sampler.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "train/rng_state.hpp"

namespace come::train {

uint32_t uniformBelow(std::mt19937& rng, uint32_t bound) {
    if (bound <= 1) return 0;
    const uint32_t limit = std::numeric_limits<uint32_t>::max() -
                           (std::numeric_limits<uint32_t>::max() % bound + 1) % bound;
    uint32_t x;
    do {
        x = static_cast<uint32_t>(rng());
    } while (x > limit);
    return x % bound;
}

BatchSampler::BatchSampler(int64_t datasetSize, uint64_t seed) : size_(datasetSize) {
    if (datasetSize < 1 || datasetSize > std::numeric_limits<uint32_t>::max())
        throw std::runtime_error("batch sampler: dataset size " + std::to_string(datasetSize) +
                                 " must be in [1, 2^32)");
    rng_.seed(static_cast<uint32_t>(mixSeed(seed, 0x5a3b1e) & 0xffffffffu));
    shuffle();
}

BatchSampler::BatchSampler(int64_t datasetSize, uint64_t seed, std::vector<double> weights)
    : BatchSampler(datasetSize, seed) {
    if (weights.empty()) return;
    if (static_cast<int64_t>(weights.size()) != datasetSize)
        throw std::runtime_error("batch sampler: " + std::to_string(weights.size()) +
                                 " weights for " + std::to_string(datasetSize) + " items");
    double total = 0.0;
    for (double w : weights) {
        if (!std::isfinite(w) || w < 0.0)
            throw std::runtime_error("batch sampler: weights must be finite and non-negative");
        total += w;
        cumulative_.push_back(total);
    }
    if (!(total > 0.0)) throw std::runtime_error("batch sampler: every weight is zero");
    rng_ = epochStart_;  // the first epoch is drawn again, now by weight
    shuffle();
}

namespace {

// FNV-1a over the weights' bytes: a resumed run must draw from the same distribution.
std::string weightsFingerprint(const std::vector<double>& cumulative) {
    uint64_t h = 1469598103934665603ull;
    for (double v : cumulative) {
        unsigned char bytes[sizeof(double)];
        std::memcpy(bytes, &v, sizeof v);
        for (unsigned char b : bytes) h = (h ^ b) * 1099511628211ull;
    }
    return cumulative.empty() ? "none" : std::to_string(h);
}

}  // namespace

void BatchSampler::shuffle() {
    epochStart_ = rng_;
    order_.resize(static_cast<size_t>(size_));
    position_ = 0;
    if (!cumulative_.empty()) {
        // One 32-bit draw per item, mapped to the cumulative weights (the same on every
        // platform, unlike std::discrete_distribution).
        const double total = cumulative_.back();
        for (auto& item : order_) {
            const double u = (static_cast<double>(rng_()) + 0.5) / 4294967296.0 * total;
            const auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), u);
            item = std::min<int64_t>(it - cumulative_.begin(), size_ - 1);
        }
        return;
    }
    std::iota(order_.begin(), order_.end(), int64_t{0});
    for (int64_t i = size_ - 1; i > 0; --i)
        std::swap(order_[static_cast<size_t>(i)],
                  order_[uniformBelow(rng_, static_cast<uint32_t>(i + 1))]);
}

std::vector<int64_t> BatchSampler::next(int64_t count) {
    if (size_ == 0) throw std::runtime_error("batch sampler: no dataset size set");
    std::vector<int64_t> out;
    out.reserve(static_cast<size_t>(count));
    while (static_cast<int64_t>(out.size()) < count) {
        if (position_ == size_) {
            ++epoch_;
            shuffle();
        }
        out.push_back(order_[static_cast<size_t>(position_++)]);
    }
    return out;
}

nlohmann::json BatchSampler::state() const {
    return {{"dataset_size", size_},
            {"epoch", epoch_},
            {"position", position_},
            {"weights", weightsFingerprint(cumulative_)},
            {"mt19937", mt19937State(epochStart_)}};
}

void BatchSampler::setState(const nlohmann::json& state, const std::string& source) {
    const std::string where = source + ": sampler";
    if (!state.is_object()) throw std::runtime_error(where + " is not an object");
    auto integer = [&](const char* key) -> int64_t {
        auto it = state.find(key);
        if (it == state.end() || !it->is_number_integer())
            throw std::runtime_error(where + "." + key + " is missing or not an integer");
        return it->get<int64_t>();
    };
    const int64_t size = integer("dataset_size");
    if (size != size_)
        throw std::runtime_error(where + ".dataset_size is " + std::to_string(size) +
                                 ", this dataset has " + std::to_string(size_) + " items");
    // Checkpoints written before weighted sampling existed carry no fingerprint: unweighted.
    auto weights = state.find("weights");
    if (weights != state.end() && !weights->is_string())
        throw std::runtime_error(where + ".weights is not a string");
    const std::string fingerprint = weights == state.end() ? "none" : weights->get<std::string>();
    if (fingerprint != weightsFingerprint(cumulative_))
        throw std::runtime_error(where + ": the run's sample weights differ from these (" +
                                 "a changed balance setting or dataset); start a new run");
    const int64_t epoch = integer("epoch");
    const int64_t position = integer("position");
    if (epoch < 0 || position < 0 || position > size_)
        throw std::runtime_error(where + ": epoch or position out of range");
    auto text = state.find("mt19937");
    if (text == state.end() || !text->is_string())
        throw std::runtime_error(where + ".mt19937 is missing or not a string");
    setMt19937State(rng_, text->get<std::string>(), where);
    shuffle();
    epoch_ = epoch;
    position_ = position;
}

}  // namespace come::train
