#include "eval/evaluator_model.hpp"

#include <algorithm>
#include <stdexcept>

#include "come/skeleton/humanml3d.hpp"

namespace come::eval {
namespace {

namespace rnn = torch::nn::utils::rnn;

// The final hidden states of both directions of a GRU over a packed, padded batch.
torch::Tensor bidirectionalSummary(torch::nn::GRU& gru, const torch::Tensor& input,
                                   const torch::Tensor& lengths) {
    const auto packed = rnn::pack_padded_sequence(input, lengths.to(torch::kCPU),
                                                  /*batch_first=*/true, /*enforce_sorted=*/false);
    auto [output, hidden] = gru->forward_with_packed_input(packed);
    (void)output;
    // hidden (2, B, H): forward direction's last valid step, backward direction's first step
    return torch::cat({hidden[0], hidden[1]}, 1);
}

int64_t positive(const nlohmann::json& j, const char* key, int64_t fallback, int64_t max,
                 const std::string& source) {
    if (!j.contains(key)) return fallback;
    if (!j.at(key).is_number_integer())
        throw std::runtime_error(source + ": field \"" + key + "\" must be an integer");
    const auto v = j.at(key).get<int64_t>();
    if (v < 1 || v > max)
        throw std::runtime_error(source + ": field \"" + key + "\" must be in 1.." +
                                 std::to_string(max));
    return v;
}

}  // namespace

nlohmann::json EvaluatorConfig::toJson() const {
    return {{"word_vocab", wordVocab},       {"pos_vocab", posVocab},
            {"word_dim", wordDim},           {"pos_dim", posDim},
            {"text_hidden", textHidden},     {"movement_dim", movementDim},
            {"motion_hidden", motionHidden}, {"embed_dim", embedDim},
            {"temperature", temperature}};
}

EvaluatorConfig EvaluatorConfig::fromJson(const nlohmann::json& j, const std::string& source) {
    if (!j.is_object()) throw std::runtime_error(source + ": evaluator config must be an object");
    static const std::vector<std::string> known = {"word_vocab",    "pos_vocab",   "word_dim",
                                                   "pos_dim",       "text_hidden", "movement_dim",
                                                   "motion_hidden", "embed_dim",   "temperature"};
    for (const auto& [key, value] : j.items())
        if (std::find(known.begin(), known.end(), key) == known.end())
            throw std::runtime_error(source + ": unknown field \"" + key + "\"");
    EvaluatorConfig c;
    c.wordVocab = positive(j, "word_vocab", 0, 100000, source);
    c.posVocab = positive(j, "pos_vocab", 0, 100000, source);
    c.wordDim = positive(j, "word_dim", c.wordDim, 4096, source);
    c.posDim = positive(j, "pos_dim", c.posDim, 1024, source);
    c.textHidden = positive(j, "text_hidden", c.textHidden, 4096, source);
    c.movementDim = positive(j, "movement_dim", c.movementDim, 4096, source);
    c.motionHidden = positive(j, "motion_hidden", c.motionHidden, 4096, source);
    c.embedDim = positive(j, "embed_dim", c.embedDim, 4096, source);
    if (j.contains("temperature")) {
        if (!j.at("temperature").is_number())
            throw std::runtime_error(source + ": field \"temperature\" must be a number");
        c.temperature = j.at("temperature").get<double>();
    }
    if (!(c.temperature > 1e-4 && c.temperature <= 10.0))
        throw std::runtime_error(source + ": field \"temperature\" must be in (1e-4, 10]");
    if (c.wordVocab < 4 || c.posVocab < 4)
        throw std::runtime_error(source + ": fields \"word_vocab\" and \"pos_vocab\" must be >= 4");
    return c;
}

CaptionEncoderImpl::CaptionEncoderImpl(const EvaluatorConfig& c) {
    words_ = register_module("words", torch::nn::Embedding(c.wordVocab, c.wordDim));
    pos_ = register_module("pos", torch::nn::Embedding(c.posVocab, c.posDim));
    gru_ = register_module("gru",
                           torch::nn::GRU(torch::nn::GRUOptions(c.wordDim + c.posDim, c.textHidden)
                                              .batch_first(true)
                                              .bidirectional(true)));
    out_ = register_module("out", torch::nn::Linear(2 * c.textHidden, c.embedDim));
}

torch::Tensor CaptionEncoderImpl::forward(const CaptionBatch& b) {
    const torch::Tensor x = torch::cat({words_(b.words), pos_(b.pos)}, -1);
    const torch::Tensor h = bidirectionalSummary(gru_, x, b.lengths);
    return torch::nn::functional::normalize(out_(h),
                                            torch::nn::functional::NormalizeFuncOptions().dim(1));
}

MotionEncoderImpl::MotionEncoderImpl(const EvaluatorConfig& c) {
    // Two stride-2 convolutions (kernel 4, padding 1) halve the length twice: T -> T / 4.
    conv1_ = register_module(
        "conv1", torch::nn::Conv1d(
                     torch::nn::Conv1dOptions(kFeatureDim, c.movementDim, 4).stride(2).padding(1)));
    conv2_ = register_module(
        "conv2",
        torch::nn::Conv1d(
            torch::nn::Conv1dOptions(c.movementDim, c.movementDim, 4).stride(2).padding(1)));
    gru_ =
        register_module("gru", torch::nn::GRU(torch::nn::GRUOptions(c.movementDim, c.motionHidden)
                                                  .batch_first(true)
                                                  .bidirectional(true)));
    out_ = register_module("out", torch::nn::Linear(2 * c.motionHidden, c.embedDim));
}

torch::Tensor MotionEncoderImpl::forward(const MotionBatch& b) {
    torch::Tensor x = b.features.transpose(1, 2);  // (B, 263, T)
    x = torch::leaky_relu(conv1_(x), 0.2);
    x = torch::leaky_relu(conv2_(x), 0.2).transpose(1, 2);  // (B, T/4, C)
    const torch::Tensor steps =
        torch::clamp(b.lengths.to(torch::kCPU) / kEvaluatorUnit, 1, x.size(1));
    const torch::Tensor h = bidirectionalSummary(gru_, x, steps);
    return torch::nn::functional::normalize(out_(h),
                                            torch::nn::functional::NormalizeFuncOptions().dim(1));
}

EvaluatorImpl::EvaluatorImpl(const EvaluatorConfig& config) : config_(config) {
    text = register_module("text", CaptionEncoder(config));
    motion = register_module("motion", MotionEncoder(config));
}

torch::Tensor EvaluatorImpl::contrastiveLoss(const torch::Tensor& m, const torch::Tensor& t,
                                             const torch::Tensor& same) const {
    const int64_t n = m.size(0);
    torch::Tensor logits = m.matmul(t.t()) / config_.temperature;
    const torch::Tensor eye = torch::eye(n, torch::TensorOptions().dtype(torch::kBool));
    const torch::Tensor ignore = same.logical_and(eye.logical_not());
    logits = logits.masked_fill(ignore, -1e9);
    const torch::Tensor target = torch::arange(n, torch::kLong);
    return 0.5 * (torch::nn::functional::cross_entropy(logits, target) +
                  torch::nn::functional::cross_entropy(logits.t(), target));
}

}  // namespace come::eval
