#include "model/masks.hpp"

#include <stdexcept>

namespace come::model {

torch::Tensor downsampleMask(const torch::Tensor& mask, int64_t factor) {
    if (factor == 1) return mask;
    const int64_t b = mask.size(0);
    const int64_t t = mask.size(1);
    const int64_t n = (t + factor - 1) / factor;
    torch::Tensor padded = mask;
    if (n * factor != t)
        padded = torch::constant_pad_nd(mask.to(torch::kUInt8), {0, n * factor - t});
    return padded.reshape({b, n, factor}).to(torch::kBool).any(2);
}

torch::Tensor upsampleMask(const torch::Tensor& mask, int64_t factor) {
    if (factor == 1) return mask;
    return mask.repeat_interleave(factor, 1);
}

torch::Tensor maskChannelsFirst(const torch::Tensor& x, const torch::Tensor& mask) {
    return x * mask.unsqueeze(1).to(x.scalar_type());
}

torch::Tensor maskTokens(const torch::Tensor& x, const torch::Tensor& mask) {
    return x * mask.unsqueeze(2).to(x.scalar_type());
}

torch::Tensor maskedMeanTokens(const torch::Tensor& x, const torch::Tensor& mask) {
    const torch::Tensor m = mask.unsqueeze(2).to(x.scalar_type());
    return (x * m).sum(1) / m.sum(1).clamp_min(1.0);
}

torch::Tensor lengthsToMask(const torch::Tensor& lengths, int64_t maxLength) {
    const torch::Tensor steps = torch::arange(
        maxLength, torch::TensorOptions().dtype(torch::kLong).device(lengths.device()));
    return steps.unsqueeze(0) < lengths.to(torch::kLong).unsqueeze(1);
}

void checkRank(const torch::Tensor& t, int64_t rank, const std::string& what) {
    if (!t.defined()) throw std::runtime_error(what + ": tensor is missing");
    if (t.dim() != rank)
        throw std::runtime_error(what + ": expected " + std::to_string(rank) + " dimensions, got " +
                                 std::to_string(t.dim()));
}

void checkSize(const torch::Tensor& t, int64_t dim, int64_t size, const std::string& what) {
    if (t.size(dim) != size)
        throw std::runtime_error(what + ": expected size " + std::to_string(size) +
                                 " in dimension " + std::to_string(dim) + ", got " +
                                 std::to_string(t.size(dim)));
}

void checkMask(const torch::Tensor& mask, int64_t batch, int64_t length, const std::string& what) {
    checkRank(mask, 2, what);
    if (mask.scalar_type() != torch::kBool)
        throw std::runtime_error(what + ": expected a bool mask (true = valid)");
    checkSize(mask, 0, batch, what);
    checkSize(mask, 1, length, what);
}

void checkFloating(const torch::Tensor& t, const std::string& what) {
    if (!t.is_floating_point()) throw std::runtime_error(what + ": expected a floating tensor");
}

}  // namespace come::model
