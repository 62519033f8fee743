#include "text/clip_text_model.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "tensor/module_state.hpp"

namespace come::text {

void ClipTextConfig::validate() const {
    auto check = [](bool ok, const std::string& what) {
        if (!ok) throw std::runtime_error("CLIP text config: " + what);
    };
    check(width > 0 && width <= 16384, "width " + std::to_string(width) + " out of range");
    check(layers > 0 && layers <= 256, "layers " + std::to_string(layers) + " out of range");
    check(heads > 0 && heads <= width && width % heads == 0,
          "heads " + std::to_string(heads) + " must divide width " + std::to_string(width));
    check(contextLength >= 2 && contextLength <= 4096,
          "context length " + std::to_string(contextLength) + " out of range");
    check(vocabSize >= 2 && vocabSize <= (int64_t(1) << 24),
          "vocab size " + std::to_string(vocabSize) + " out of range");
    check(embedDim > 0 && embedDim <= 16384,
          "embed dim " + std::to_string(embedDim) + " out of range");
    check(layerNormEps > 0 && layerNormEps < 1, "layer norm eps out of range");
}

namespace {

// A sub-module that only groups children, so parameter names follow OpenAI's nesting
// ("transformer.resblocks.N...", "attn.out_proj", "mlp.c_fc").

torch::nn::LayerNorm makeLayerNorm(int64_t width, double eps) {
    return torch::nn::LayerNorm(torch::nn::LayerNormOptions({width}).eps(eps));
}

}  // namespace

ClipResidualBlockImpl::ClipResidualBlockImpl(int64_t width, int64_t heads, double eps)
    : width_(width), heads_(heads) {
    ln1_ = register_module("ln_1", makeLayerNorm(width, eps));
    ln2_ = register_module("ln_2", makeLayerNorm(width, eps));
    auto attn = register_module("attn", std::make_shared<ModuleGroup>());
    inProjWeight_ = attn->register_parameter("in_proj_weight", torch::empty({3 * width, width}));
    inProjBias_ = attn->register_parameter("in_proj_bias", torch::zeros({3 * width}));
    outProj_ = attn->register_module("out_proj", torch::nn::Linear(width, width));
    auto mlp = register_module("mlp", std::make_shared<ModuleGroup>());
    fc_ = mlp->register_module("c_fc", torch::nn::Linear(width, 4 * width));
    proj_ = mlp->register_module("c_proj", torch::nn::Linear(4 * width, width));
    torch::nn::init::xavier_uniform_(inProjWeight_);
}

torch::Tensor ClipResidualBlockImpl::forward(const torch::Tensor& x, const torch::Tensor& mask) {
    const auto b = x.size(0), l = x.size(1);
    const int64_t headDim = width_ / heads_;
    auto h = ln1_(x);
    const auto qkv = torch::nn::functional::linear(h, inProjWeight_, inProjBias_).chunk(3, -1);
    auto split = [&](const torch::Tensor& t) {
        return t.reshape({b, l, heads_, headDim}).transpose(1, 2);  // (B, H, L, D)
    };
    // Scale q before the product, as PyTorch's multi_head_attention_forward does.
    const auto q = split(qkv[0]) / std::sqrt(double(headDim));
    const auto k = split(qkv[1]), v = split(qkv[2]);
    auto scores = torch::matmul(q, k.transpose(-2, -1)) + mask;  // (B, H, L, L)
    auto attended = torch::matmul(torch::softmax(scores, -1), v);
    attended = attended.transpose(1, 2).reshape({b, l, width_});
    auto y = x + outProj_(attended);
    auto u = fc_(ln2_(y));
    u = u * torch::sigmoid(1.702 * u);  // QuickGELU
    return y + proj_(u);
}

ClipTextTransformerImpl::ClipTextTransformerImpl(const ClipTextConfig& config) : config_(config) {
    config_.validate();
    tokenEmbedding_ =
        register_module("token_embedding", torch::nn::Embedding(config_.vocabSize, config_.width));
    positionalEmbedding_ = register_parameter(
        "positional_embedding", torch::randn({config_.contextLength, config_.width}) * 0.01);
    auto transformer = register_module("transformer", std::make_shared<ModuleGroup>());
    blocks_ = transformer->register_module("resblocks", torch::nn::ModuleList());
    for (int64_t i = 0; i < config_.layers; ++i)
        blocks_->push_back(ClipResidualBlock(config_.width, config_.heads, config_.layerNormEps));
    lnFinal_ = register_module("ln_final", makeLayerNorm(config_.width, config_.layerNormEps));
    textProjection_ =
        register_parameter("text_projection", torch::randn({config_.width, config_.embedDim}) /
                                                  std::sqrt(double(config_.width)));
}

ClipTextOutput ClipTextTransformerImpl::forward(const torch::Tensor& tokensIn) {
    if (tokensIn.dim() != 2 || tokensIn.size(1) < 1 || tokensIn.size(1) > config_.contextLength)
        throw std::runtime_error("CLIP text tower: tokens must be (B, L) with 1 <= L <= " +
                                 std::to_string(config_.contextLength));
    const auto tokens = tokensIn.to(torch::kInt64);
    if (tokens.numel() > 0 &&
        (tokens.min().item<int64_t>() < 0 || tokens.max().item<int64_t>() >= config_.vocabSize))
        throw std::runtime_error("CLIP text tower: token id outside the vocabulary of " +
                                 std::to_string(config_.vocabSize));
    const auto l = tokens.size(1);
    auto x = tokenEmbedding_(tokens) + positionalEmbedding_.slice(0, 0, l);
    // Additive causal mask: position i attends to positions 0..i only.
    const auto mask =
        torch::full({l, l}, -std::numeric_limits<float>::infinity(), x.options()).triu(1);
    for (const auto& block : *blocks_) x = block->as<ClipResidualBlock>()->forward(x, mask);
    ClipTextOutput out;
    out.features = lnFinal_(x);
    out.eotIndex = tokens.argmax(-1);
    const auto rows = torch::arange(tokens.size(0), tokens.options());
    out.sentence = torch::matmul(out.features.index({rows, out.eotIndex}), textProjection_);
    return out;
}

}  // namespace come::text
