#include "text/bert_model.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "come/skeleton/atomic_file.hpp"

namespace come::text {

namespace {

constexpr size_t kMaxBertConfigBytes = size_t(1) << 20;

torch::nn::LayerNorm bertLayerNorm(int64_t width, double eps) {
    return torch::nn::LayerNorm(torch::nn::LayerNormOptions({width}).eps(eps));
}

}  // namespace

BertConfig BertConfig::fromFile(const std::filesystem::path& path) {
    const std::string source = path.string();
    nlohmann::json doc;
    try {
        doc = nlohmann::json::parse(come::readFileLimited(path, kMaxBertConfigBytes));
    } catch (const nlohmann::json::exception& e) {
        throw std::runtime_error(source + ": not valid JSON: " + e.what());
    }
    if (!doc.is_object()) throw std::runtime_error(source + ": expected a JSON object");
    auto integer = [&](const char* field) -> int64_t {
        const auto it = doc.find(field);
        if (it == doc.end() || !it->is_number_integer())
            throw std::runtime_error(source + ": field '" + field + "' missing or not an integer");
        return it->get<int64_t>();
    };
    auto text = [&](const char* field, const std::string& expected) {
        const auto it = doc.find(field);
        if (it == doc.end() || !it->is_string() || it->get<std::string>() != expected)
            throw std::runtime_error(source + ": field '" + field + "' must be \"" + expected +
                                     "\"");
    };
    text("model_type", "bert");
    text("hidden_act", "gelu");
    if (doc.contains("position_embedding_type")) text("position_embedding_type", "absolute");
    BertConfig c;
    c.vocabSize = integer("vocab_size");
    c.hidden = integer("hidden_size");
    c.layers = integer("num_hidden_layers");
    c.heads = integer("num_attention_heads");
    c.intermediate = integer("intermediate_size");
    c.maxPositions = integer("max_position_embeddings");
    c.typeVocabSize = integer("type_vocab_size");
    const auto eps = doc.find("layer_norm_eps");
    if (eps == doc.end() || !eps->is_number())
        throw std::runtime_error(source + ": field 'layer_norm_eps' missing or not a number");
    c.layerNormEps = eps->get<double>();
    try {
        c.validate();
    } catch (const std::runtime_error& e) {
        throw std::runtime_error(source + ": " + e.what());
    }
    return c;
}

void BertConfig::validate() const {
    auto check = [](bool ok, const char* field, int64_t value) {
        if (!ok)
            throw std::runtime_error(std::string("BERT config: ") + field + " = " +
                                     std::to_string(value) + " is out of range");
    };
    check(vocabSize >= 8 && vocabSize <= (int64_t(1) << 22), "vocab_size", vocabSize);
    check(hidden >= 1 && hidden <= 8192, "hidden_size", hidden);
    check(layers >= 1 && layers <= 128, "num_hidden_layers", layers);
    check(heads >= 1 && heads <= hidden && hidden % heads == 0, "num_attention_heads", heads);
    check(intermediate >= 1 && intermediate <= 65536, "intermediate_size", intermediate);
    check(maxPositions >= 2 && maxPositions <= 65536, "max_position_embeddings", maxPositions);
    check(typeVocabSize >= 1 && typeVocabSize <= 1024, "type_vocab_size", typeVocabSize);
    if (!(layerNormEps > 0 && layerNormEps < 1))
        throw std::runtime_error("BERT config: layer_norm_eps = " + std::to_string(layerNormEps) +
                                 " is out of range");
}

BertLayerImpl::BertLayerImpl(const BertConfig& c) : heads_(c.heads) {
    auto attention = register_module("attention", std::make_shared<ModuleGroup>());
    auto self = attention->register_module("self", std::make_shared<ModuleGroup>());
    query_ = self->register_module("query", torch::nn::Linear(c.hidden, c.hidden));
    key_ = self->register_module("key", torch::nn::Linear(c.hidden, c.hidden));
    value_ = self->register_module("value", torch::nn::Linear(c.hidden, c.hidden));
    auto attentionOutput = attention->register_module("output", std::make_shared<ModuleGroup>());
    attentionDense_ =
        attentionOutput->register_module("dense", torch::nn::Linear(c.hidden, c.hidden));
    attentionNorm_ =
        attentionOutput->register_module("LayerNorm", bertLayerNorm(c.hidden, c.layerNormEps));
    auto intermediate = register_module("intermediate", std::make_shared<ModuleGroup>());
    intermediateDense_ =
        intermediate->register_module("dense", torch::nn::Linear(c.hidden, c.intermediate));
    auto output = register_module("output", std::make_shared<ModuleGroup>());
    outputDense_ = output->register_module("dense", torch::nn::Linear(c.intermediate, c.hidden));
    outputNorm_ = output->register_module("LayerNorm", bertLayerNorm(c.hidden, c.layerNormEps));
}

torch::Tensor BertLayerImpl::forward(const torch::Tensor& x, const torch::Tensor& keyBias) {
    const int64_t b = x.size(0), l = x.size(1), width = x.size(2), headDim = width / heads_;
    auto split = [&](const torch::Tensor& t) {
        return t.view({b, l, heads_, headDim}).transpose(1, 2);
    };
    const auto q = split(query_(x)), k = split(key_(x)), v = split(value_(x));
    const auto scores =
        torch::matmul(q, k.transpose(-1, -2)) / std::sqrt(double(headDim)) + keyBias;
    const auto context =
        torch::matmul(torch::softmax(scores, -1), v).transpose(1, 2).reshape({b, l, width});
    const auto attended = attentionNorm_(attentionDense_(context) + x);
    const auto hidden = torch::gelu(intermediateDense_(attended));  // exact erf form
    return outputNorm_(outputDense_(hidden) + attended);
}

BertModelImpl::BertModelImpl(const BertConfig& config) : config_(config) {
    config_.validate();
    auto embeddings = register_module("embeddings", std::make_shared<ModuleGroup>());
    wordEmbeddings_ = embeddings->register_module(
        "word_embeddings", torch::nn::Embedding(config_.vocabSize, config_.hidden));
    positionEmbeddings_ = embeddings->register_module(
        "position_embeddings", torch::nn::Embedding(config_.maxPositions, config_.hidden));
    tokenTypeEmbeddings_ = embeddings->register_module(
        "token_type_embeddings", torch::nn::Embedding(config_.typeVocabSize, config_.hidden));
    embeddingNorm_ = embeddings->register_module(
        "LayerNorm", bertLayerNorm(config_.hidden, config_.layerNormEps));
    auto encoder = register_module("encoder", std::make_shared<ModuleGroup>());
    layers_ = encoder->register_module("layer", torch::nn::ModuleList());
    for (int64_t i = 0; i < config_.layers; ++i) layers_->push_back(BertLayer(config_));
}

torch::Tensor BertModelImpl::forward(const torch::Tensor& ids, const torch::Tensor& mask) {
    TORCH_CHECK(ids.dim() == 2 && mask.sizes() == ids.sizes(),
                "BertModel: ids and mask must both be (B, L)");
    const int64_t l = ids.size(1);
    TORCH_CHECK(l >= 1 && l <= config_.maxPositions, "BertModel: length ", l, " outside 1..",
                config_.maxPositions);
    const auto positions = torch::arange(l, ids.options().dtype(torch::kInt64));
    auto x = wordEmbeddings_(ids) + positionEmbeddings_(positions).unsqueeze(0) +
             tokenTypeEmbeddings_(torch::zeros_like(positions)).unsqueeze(0);
    x = embeddingNorm_(x);
    // Padding keys get the most negative float, as transformers' extended attention mask.
    const auto keyBias = (1.0 - mask.to(x.dtype())).mul(std::numeric_limits<float>::lowest());
    const auto bias = keyBias.view({ids.size(0), 1, 1, l});
    for (const auto& layer : *layers_) x = layer->as<BertLayer>()->forward(x, bias);
    return x;
}

void loadBertWeights(BertModel& model, const std::filesystem::path& path) {
    const std::string source = path.string();
    auto tensors = come::loadTensors(path);
    const int64_t hidden = model->config().hidden, positions = model->config().maxPositions;
    auto checkAndDrop = [&](const std::string& name, std::vector<int64_t> shape) {
        const auto it = tensors.find(name);
        if (it == tensors.end()) return;
        if (it->second.sizes() != torch::IntArrayRef(shape))
            throw std::runtime_error(source + ": tensor '" + name + "' has shape " +
                                     c10::str(it->second.sizes()) + ", expected " +
                                     c10::str(torch::IntArrayRef(shape)));
        if (name == "embeddings.position_ids" &&
            !torch::equal(it->second.to(torch::kInt64).view({positions}),
                          torch::arange(positions, torch::kInt64)))
            throw std::runtime_error(source + ": tensor 'embeddings.position_ids' is not 0.." +
                                     std::to_string(positions - 1));
        tensors.erase(it);
    };
    checkAndDrop("embeddings.position_ids", {1, positions});
    checkAndDrop("pooler.dense.weight", {hidden, hidden});
    checkAndDrop("pooler.dense.bias", {hidden});
    come::loadModuleState(*model, tensors, source);
}

}  // namespace come::text
