#include "text/sentence_encoder.hpp"

#include <nlohmann/json.hpp>
#include <stdexcept>

#include "come/skeleton/atomic_file.hpp"

namespace come::text {

namespace {

constexpr size_t kMaxSentenceConfigBytes = size_t(1) << 20;

nlohmann::json readSentenceConfig(const std::filesystem::path& path) {
    try {
        return nlohmann::json::parse(come::readFileLimited(path, kMaxSentenceConfigBytes));
    } catch (const nlohmann::json::exception& e) {
        throw std::runtime_error(path.string() + ": not valid JSON: " + e.what());
    }
}

[[noreturn]] void failSentenceConfig(const std::filesystem::path& path, const std::string& what) {
    throw std::runtime_error(path.string() + ": " + what);
}

// modules.json must list exactly Transformer, Pooling (1_Pooling) and Normalize, in that order.
void checkSentenceModules(const std::filesystem::path& path) {
    const auto doc = readSentenceConfig(path);
    static const char* kExpected[] = {"sentence_transformers.models.Transformer",
                                      "sentence_transformers.models.Pooling",
                                      "sentence_transformers.models.Normalize"};
    if (!doc.is_array() || doc.size() != std::size(kExpected))
        failSentenceConfig(path, "expected 3 modules (Transformer, Pooling, Normalize)");
    for (size_t i = 0; i < doc.size(); ++i) {
        const auto& m = doc[i];
        if (!m.is_object() || !m.contains("type") || !m["type"].is_string() ||
            m["type"].get<std::string>() != kExpected[i])
            failSentenceConfig(path,
                               "module " + std::to_string(i) + " must be of type " + kExpected[i]);
    }
    if (!doc[1].contains("path") || doc[1]["path"] != "1_Pooling")
        failSentenceConfig(path, "module 1 (Pooling) must have path \"1_Pooling\"");
}

void checkMeanPooling(const std::filesystem::path& path, int64_t hidden) {
    const auto doc = readSentenceConfig(path);
    if (!doc.is_object()) failSentenceConfig(path, "expected a JSON object");
    const auto dim = doc.find("word_embedding_dimension");
    if (dim == doc.end() || !dim->is_number_integer() || dim->get<int64_t>() != hidden)
        failSentenceConfig(path, "'word_embedding_dimension' must be " + std::to_string(hidden));
    // Mean pooling only; every other mode must be absent or false.
    for (const auto& [key, value] : doc.items()) {
        if (key.rfind("pooling_mode_", 0) != 0) continue;
        if (!value.is_boolean()) failSentenceConfig(path, "'" + key + "' must be true or false");
        if (value.get<bool>() != (key == "pooling_mode_mean_tokens"))
            failSentenceConfig(path, "only mean pooling is supported ('" + key + "' is " +
                                         (value.get<bool>() ? "true" : "false") + ")");
    }
    if (!doc.value("pooling_mode_mean_tokens", false))
        failSentenceConfig(path, "'pooling_mode_mean_tokens' must be true");
}

int64_t readMaxSeqLength(const std::filesystem::path& path, int64_t maxPositions) {
    const auto doc = readSentenceConfig(path);
    const auto it = doc.is_object() ? doc.find("max_seq_length") : doc.end();
    if (it == doc.end() || !it->is_number_integer())
        failSentenceConfig(path, "'max_seq_length' missing or not an integer");
    const int64_t n = it->get<int64_t>();
    if (n < 2 || n > maxPositions)
        failSentenceConfig(path, "'max_seq_length' = " + std::to_string(n) + " outside 2.." +
                                     std::to_string(maxPositions));
    return n;
}

}  // namespace

SentenceEncoder::SentenceEncoder(BertTokenizer tokenizer, BertModel model, int64_t maxSeqLength)
    : tokenizer_(std::move(tokenizer)), model_(std::move(model)), maxSeqLength_(maxSeqLength) {
    if (tokenizer_.vocabSize() != model_->config().vocabSize)
        throw std::runtime_error(
            "sentence encoder: vocabulary of " + std::to_string(tokenizer_.vocabSize()) +
            " tokens does not match the model's " + std::to_string(model_->config().vocabSize));
    if (maxSeqLength_ < 2 || maxSeqLength_ > model_->config().maxPositions)
        throw std::runtime_error("sentence encoder: maximum length " +
                                 std::to_string(maxSeqLength_) + " outside 2.." +
                                 std::to_string(model_->config().maxPositions));
    model_->eval();
}

std::unique_ptr<SentenceEncoder> SentenceEncoder::load(const std::filesystem::path& dir) {
    if (!std::filesystem::is_directory(dir))
        throw std::runtime_error(dir.string() +
                                 ": sentence encoder folder not found (run "
                                 "tools/text/fetch_sentence_encoder.py)");
    const auto config = BertConfig::fromFile(dir / "config.json");
    checkSentenceModules(dir / "modules.json");
    checkMeanPooling(dir / "1_Pooling" / "config.json", config.hidden);
    const int64_t maxSeqLength =
        readMaxSeqLength(dir / "sentence_bert_config.json", config.maxPositions);
    auto tokenizer = BertTokenizer::fromFile(dir / "vocab.txt");
    BertModel model(config);
    loadBertWeights(model, dir / "model.safetensors");
    return std::make_unique<SentenceEncoder>(std::move(tokenizer), std::move(model), maxSeqLength);
}

TextEncoding SentenceEncoder::encode(const std::vector<std::string>& prompts) const {
    if (prompts.empty() || prompts.size() > kMaxPromptsPerBatch)
        throw std::runtime_error("sentence encoder: batch of " + std::to_string(prompts.size()) +
                                 " prompts (1.." + std::to_string(kMaxPromptsPerBatch) +
                                 " allowed)");
    TextEncoding result;
    result.unknownWords.resize(prompts.size());
    std::vector<std::vector<int32_t>> ids(prompts.size());
    size_t longest = 0;
    for (size_t i = 0; i < prompts.size(); ++i) {
        try {
            ids[i] =
                tokenizer_.tokenize(prompts[i], size_t(maxSeqLength_), &result.unknownWords[i]);
        } catch (const std::runtime_error& e) {
            throw std::runtime_error("sentence encoder: prompt " + std::to_string(i) + ": " +
                                     e.what());
        }
        longest = std::max(longest, ids[i].size());
    }
    const int64_t b = int64_t(prompts.size()), l = int64_t(longest);
    auto tokens = torch::full({b, l}, int64_t(tokenizer_.padId()), torch::kInt64);
    auto mask = torch::zeros({b, l}, torch::kBool);
    auto tokenAcc = tokens.accessor<int64_t, 2>();
    auto maskAcc = mask.accessor<bool, 2>();
    for (int64_t i = 0; i < b; ++i)
        for (size_t j = 0; j < ids[size_t(i)].size(); ++j) {
            tokenAcc[i][int64_t(j)] = ids[size_t(i)][j];
            maskAcc[i][int64_t(j)] = true;
        }

    torch::NoGradGuard noGrad;
    BertModel model = model_;  // shares the module; forward is not const
    const auto device = model->parameters().front().device();
    tokens = tokens.to(device);
    mask = mask.to(device);
    const auto states = model->forward(tokens, mask);
    const auto weights = mask.unsqueeze(-1).to(states.dtype());
    result.words = states * weights;
    // sentence-transformers: sum over real tokens / their count (clamped at 1e-9), then
    // F.normalize (eps 1e-12).
    const auto mean = result.words.sum(1) / weights.sum(1).clamp_min(1e-9);
    result.sentence = mean / mean.norm(2, -1, true).clamp_min(1e-12);
    result.wordMask = mask;
    return result;
}

}  // namespace come::text
