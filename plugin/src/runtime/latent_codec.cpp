#include "runtime/latent_codec.hpp"

namespace come {

namespace {

torch::Tensor row(const std::vector<float>& values, const torch::Device& device) {
    return torch::tensor(values).view({1, 1, static_cast<int64_t>(values.size())}).to(device);
}

}  // namespace

torch::Tensor decodeLatents(const LoadedModel& model, const torch::Tensor& z,
                            const torch::Tensor& latentMask, const torch::Tensor& frameMask) {
    const torch::Device device = model.placement.device;
    const auto& stats = model.manifest.latentStats;
    // Undo the latent standardisation, zero padded tokens, decode, denormalise.
    const torch::Tensor latent =
        (z.to(device, torch::kFloat32) * row(stats.std, device) + row(stats.mean, device)) *
        latentMask.unsqueeze(-1).to(device, torch::kFloat32);
    model::MoCmae mocmae = model.mocmae;
    torch::Tensor features = mocmae->decode(latent, latentMask.to(device), frameMask.to(device));
    return (features * row(model.featureStats.std, device) + row(model.featureStats.mean, device)) *
           frameMask.unsqueeze(-1).to(device, features.scalar_type());
}

torch::Tensor encodeFeatures(const LoadedModel& model, const torch::Tensor& features,
                             const torch::Tensor& frameMask) {
    const torch::Device device = model.placement.device;
    const torch::Tensor mask = frameMask.to(device);
    const torch::Tensor normalised =
        (features.to(device, torch::kFloat32) - row(model.featureStats.mean, device)) /
        row(model.featureStats.std, device) * mask.unsqueeze(-1).to(torch::kFloat32);
    model::MoCmae mocmae = model.mocmae;
    const model::MoCmaeEncoding encoding = mocmae->encode(normalised, mask);
    const auto& stats = model.manifest.latentStats;
    return (encoding.mean - row(stats.mean, device)) / row(stats.std, device) *
           encoding.latentMask.unsqueeze(-1).to(torch::kFloat32);
}

}  // namespace come
