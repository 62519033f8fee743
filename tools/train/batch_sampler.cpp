#include "train/batch_sampler.hpp"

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

void BatchSampler::shuffle() {
    epochStart_ = rng_;
    order_.resize(static_cast<size_t>(size_));
    std::iota(order_.begin(), order_.end(), int64_t{0});
    for (int64_t i = size_ - 1; i > 0; --i)
        std::swap(order_[static_cast<size_t>(i)],
                  order_[uniformBelow(rng_, static_cast<uint32_t>(i + 1))]);
    position_ = 0;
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
