#include "text/default_text_model.hpp"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "tensor/module_state.hpp"

namespace come::text {

namespace {

[[noreturn]] void failDefaultText(const std::string& source, const std::string& what) {
    throw std::runtime_error(source + ": " + what);
}

}  // namespace

void DefaultTextConfig::validate() const {
    auto check = [](bool ok, const std::string& field, int64_t value) {
        if (!ok)
            throw std::runtime_error("default text encoder config: field '" + field + "' value " +
                                     std::to_string(value) + " out of range");
    };
    check(vocabSize >= 3 && vocabSize <= 1000000, "vocab_size", vocabSize);
    check(width >= 1 && width <= 4096, "width", width);
    check(layers >= 0 && layers <= 64, "layers", layers);
    check(heads >= 1 && width % heads == 0, "heads", heads);
    check(mlpWidth >= 1 && mlpWidth <= 65536, "mlp_width", mlpWidth);
    check(maxWords >= 2 && maxWords <= 1024, "max_words", maxWords);
    check(sentenceDim >= 1 && sentenceDim <= 4096, "sentence_dim", sentenceDim);
    if (!(dropout >= 0 && dropout < 1))
        throw std::runtime_error("default text encoder config: field 'dropout' out of [0, 1)");
}

nlohmann::json DefaultTextConfig::toJson() const {
    return {{"vocab_size", vocabSize},
            {"width", width},
            {"layers", layers},
            {"heads", heads},
            {"mlp_width", mlpWidth},
            {"max_words", maxWords},
            {"sentence_dim", sentenceDim},
            {"dropout", dropout},
            {"pooling", pooling == SentencePooling::Bos ? "bos" : "masked_mean"}};
}

DefaultTextConfig DefaultTextConfig::fromJson(const nlohmann::json& json,
                                              const std::string& source) {
    if (!json.is_object())
        failDefaultText(source, "default text encoder config: expected a JSON object");
    DefaultTextConfig c;
    auto integer = [&](const char* field, int64_t& out) {
        const auto it = json.find(field);
        if (it == json.end() || !it->is_number_integer())
            failDefaultText(source, std::string("default text encoder config: field '") + field +
                                        "': expected an integer");
        out = it->get<int64_t>();
    };
    integer("vocab_size", c.vocabSize);
    integer("width", c.width);
    integer("layers", c.layers);
    integer("heads", c.heads);
    integer("mlp_width", c.mlpWidth);
    integer("max_words", c.maxWords);
    integer("sentence_dim", c.sentenceDim);
    const auto dropout = json.find("dropout");
    if (dropout == json.end() || !dropout->is_number())
        failDefaultText(source, "default text encoder config: field 'dropout': expected a number");
    c.dropout = dropout->get<double>();
    const auto pooling = json.find("pooling");
    if (pooling == json.end() || !pooling->is_string() ||
        (*pooling != "bos" && *pooling != "masked_mean"))
        failDefaultText(
            source,
            "default text encoder config: field 'pooling': expected \"masked_mean\" or \"bos\"");
    c.pooling = *pooling == "bos" ? SentencePooling::Bos : SentencePooling::MaskedMean;
    try {
        c.validate();
    } catch (const std::runtime_error& e) {
        failDefaultText(source, e.what());
    }
    return c;
}

DefaultTextLayerImpl::DefaultTextLayerImpl(int64_t width, int64_t heads, int64_t mlpWidth,
                                           double dropout)
    : width_(width), heads_(heads) {
    ln1_ = register_module("ln_1", torch::nn::LayerNorm(torch::nn::LayerNormOptions({width})));
    auto attn = register_module("attn", std::make_shared<ModuleGroup>());
    inProjWeight_ = attn->register_parameter("in_proj_weight", torch::empty({3 * width, width}));
    inProjBias_ = attn->register_parameter("in_proj_bias", torch::zeros({3 * width}));
    outProj_ = attn->register_module("out_proj", torch::nn::Linear(width, width));
    ln2_ = register_module("ln_2", torch::nn::LayerNorm(torch::nn::LayerNormOptions({width})));
    auto mlp = register_module("mlp", std::make_shared<ModuleGroup>());
    fc1_ = mlp->register_module("fc1", torch::nn::Linear(width, mlpWidth));
    fc2_ = mlp->register_module("fc2", torch::nn::Linear(mlpWidth, width));
    dropout_ = register_module("dropout", torch::nn::Dropout(dropout));
    torch::nn::init::xavier_uniform_(inProjWeight_);
}

torch::Tensor DefaultTextLayerImpl::forward(const torch::Tensor& x, const torch::Tensor& keyMask) {
    const auto b = x.size(0), l = x.size(1);
    const int64_t headDim = width_ / heads_;
    const auto qkv =
        torch::nn::functional::linear(ln1_(x), inProjWeight_, inProjBias_).chunk(3, -1);
    auto split = [&](const torch::Tensor& t) {
        return t.reshape({b, l, heads_, headDim}).transpose(1, 2);
    };
    const auto q = split(qkv[0]) / std::sqrt(double(headDim));
    const auto scores = torch::matmul(q, split(qkv[1]).transpose(-2, -1)) + keyMask;
    auto attended = torch::matmul(torch::softmax(scores, -1), split(qkv[2]));
    attended = attended.transpose(1, 2).reshape({b, l, width_});
    auto y = x + dropout_(outProj_(attended));
    return y + dropout_(fc2_(torch::gelu(fc1_(ln2_(y)))));
}

DefaultTextModelImpl::DefaultTextModelImpl(const DefaultTextConfig& config) : config_(config) {
    config_.validate();
    wordEmbedding_ =
        register_module("word_embedding", torch::nn::Embedding(config_.vocabSize, config_.width));
    torch::nn::init::normal_(wordEmbedding_->weight, 0.0, 0.02);
    positionEmbedding_ = register_parameter("position_embedding",
                                            torch::randn({config_.maxWords, config_.width}) * 0.01);
    layers_ = register_module("layers", torch::nn::ModuleList());
    for (int64_t i = 0; i < config_.layers; ++i)
        layers_->push_back(
            DefaultTextLayer(config_.width, config_.heads, config_.mlpWidth, config_.dropout));
    lnFinal_ = register_module("ln_final",
                               torch::nn::LayerNorm(torch::nn::LayerNormOptions({config_.width})));
    sentenceProjection_ = register_module("sentence_projection",
                                          torch::nn::Linear(config_.width, config_.sentenceDim));
}

DefaultTextOutput DefaultTextModelImpl::forward(const torch::Tensor& idsIn,
                                                const torch::Tensor& maskIn) {
    if (idsIn.dim() != 2 || idsIn.size(1) < 1 || idsIn.size(1) > config_.maxWords ||
        maskIn.sizes() != idsIn.sizes())
        throw std::runtime_error("default text encoder: ids and mask must be (B, L) with L <= " +
                                 std::to_string(config_.maxWords));
    const auto ids = idsIn.to(torch::kInt64);
    const auto mask = maskIn.to(torch::kBool);
    if (ids.numel() &&
        (ids.min().item<int64_t>() < 0 || ids.max().item<int64_t>() >= config_.vocabSize))
        throw std::runtime_error("default text encoder: id outside the vocabulary of " +
                                 std::to_string(config_.vocabSize));
    if (ids.size(0) && !mask.select(1, 0).all().item<bool>())
        throw std::runtime_error("default text encoder: position 0 (<bos>) must be real");
    const auto l = ids.size(1);
    auto x = wordEmbedding_(ids) + positionEmbedding_.slice(0, 0, l);
    const auto realF = mask.to(x.dtype()).unsqueeze(-1);  // (B, L, 1)
    // Padded keys get -inf, so real positions never attend to padding (and outputs of a prompt
    // do not depend on how much its batch is padded).
    const auto keyMask =
        torch::zeros(mask.sizes(), x.options())
            .masked_fill(mask.logical_not(), -std::numeric_limits<float>::infinity())
            .view({ids.size(0), 1, 1, l});
    for (const auto& layer : *layers_) x = layer->as<DefaultTextLayer>()->forward(x, keyMask);
    x = lnFinal_(x) * realF;
    torch::Tensor pooled;
    if (config_.pooling == SentencePooling::Bos)
        pooled = x.select(1, 0);
    else
        pooled = x.sum(1) / realF.sum(1);
    return {x, sentenceProjection_(pooled)};
}

void loadDefaultTextState(DefaultTextModel& model,
                          const std::map<std::string, torch::Tensor>& tensors,
                          const std::string& source) {
    torch::NoGradGuard noGrad;
    const auto params = model->named_parameters(true);
    for (const auto& item : params) {
        const auto it = tensors.find(item.key());
        if (it == tensors.end()) failDefaultText(source, "missing tensor '" + item.key() + "'");
        if (it->second.sizes() != item.value().sizes())
            failDefaultText(
                source, "tensor '" + item.key() + "' has shape " + c10::str(it->second.sizes()) +
                            ", the configuration needs " + c10::str(item.value().sizes()));
        if (!it->second.is_floating_point())
            failDefaultText(source, "tensor '" + item.key() + "' is not floating point");
    }
    for (const auto& [name, tensor] : tensors)
        if (!params.contains(name)) failDefaultText(source, "unexpected tensor '" + name + "'");
    for (const auto& item : params) item.value().copy_(tensors.at(item.key()));
}

}  // namespace come::text
