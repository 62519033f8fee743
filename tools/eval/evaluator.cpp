#include "eval/evaluator.hpp"

#include <algorithm>
#include <stdexcept>

#include "come/skeleton/atomic_file.hpp"
#include "tensor/module_state.hpp"
#include "tensor/safetensors_torch.hpp"

namespace come::eval {
namespace {

constexpr size_t kMaxJsonBytes = 64 * 1024 * 1024;

nlohmann::json readJson(const std::filesystem::path& path) {
    try {
        return nlohmann::json::parse(readFileLimited(path, kMaxJsonBytes));
    } catch (const nlohmann::json::exception& e) {
        throw std::runtime_error(path.string() + ": invalid JSON: " + e.what());
    }
}

}  // namespace

TrainedEvaluator::TrainedEvaluator(EvaluatorConfig config, CaptionVocabulary vocabulary,
                                   NormalizationStats stats)
    : config_(config), vocabulary_(std::move(vocabulary)), stats_(std::move(stats)) {
    config_.wordVocab = vocabulary_.wordCount();
    config_.posVocab = vocabulary_.posCount();
    if (stats_.mean.size() != kFeatureDim || stats_.std.size() != kFeatureDim)
        throw std::invalid_argument("evaluator: Mean/Std must have 263 values");
    model_ = Evaluator(config_);
}

MotionBatch TrainedEvaluator::motionBatch(const std::vector<const FeatureClip*>& clips) const {
    if (clips.empty()) throw std::invalid_argument("evaluator: empty motion batch");
    std::vector<int64_t> lengths;
    int64_t longest = 0;
    for (const FeatureClip* c : clips) {
        const int64_t len = (c->frames / kEvaluatorUnit) * kEvaluatorUnit;
        if (len < kEvaluatorUnit)
            throw std::invalid_argument("evaluator: a motion of " + std::to_string(c->frames) +
                                        " frames is shorter than 4");
        lengths.push_back(len);
        longest = std::max(longest, len);
    }
    torch::Tensor x = torch::zeros({static_cast<int64_t>(clips.size()), longest, kFeatureDim});
    auto acc = x.accessor<float, 3>();
    for (size_t b = 0; b < clips.size(); ++b)
        for (int64_t f = 0; f < lengths[b]; ++f) {
            const float* row = clips[b]->frame(static_cast<int>(f));
            for (int d = 0; d < kFeatureDim; ++d)
                acc[static_cast<int64_t>(b)][f][d] =
                    (row[d] - stats_.mean[static_cast<size_t>(d)]) /
                    stats_.std[static_cast<size_t>(d)];
        }
    return {x, torch::tensor(lengths, torch::kLong)};
}

CaptionBatch TrainedEvaluator::captionBatch(const std::vector<const DatasetText*>& texts) const {
    if (texts.empty()) throw std::invalid_argument("evaluator: empty caption batch");
    std::vector<CaptionVocabulary::Encoded> enc;
    int64_t longest = 0;
    for (const DatasetText* t : texts) {
        enc.push_back(vocabulary_.encode(*t));
        longest = std::max<int64_t>(longest, static_cast<int64_t>(enc.back().words.size()));
    }
    const int64_t n = static_cast<int64_t>(texts.size());
    torch::Tensor words = torch::zeros({n, longest}, torch::kLong);
    torch::Tensor pos = torch::zeros({n, longest}, torch::kLong);
    std::vector<int64_t> lengths;
    auto w = words.accessor<int64_t, 2>();
    auto p = pos.accessor<int64_t, 2>();
    for (int64_t b = 0; b < n; ++b) {
        const auto& e = enc[static_cast<size_t>(b)];
        for (size_t i = 0; i < e.words.size(); ++i) {
            w[b][static_cast<int64_t>(i)] = e.words[i];
            p[b][static_cast<int64_t>(i)] = e.pos[i];
        }
        lengths.push_back(static_cast<int64_t>(e.words.size()));
    }
    return {words, pos, torch::tensor(lengths, torch::kLong)};
}

torch::Tensor TrainedEvaluator::embedMotions(const std::vector<const FeatureClip*>& clips,
                                             int64_t batch) {
    torch::NoGradGuard noGrad;
    model_->eval();
    std::vector<torch::Tensor> parts;
    for (size_t begin = 0; begin < clips.size(); begin += static_cast<size_t>(batch)) {
        const size_t end = std::min(clips.size(), begin + static_cast<size_t>(batch));
        std::vector<const FeatureClip*> slice(clips.begin() + static_cast<std::ptrdiff_t>(begin),
                                              clips.begin() + static_cast<std::ptrdiff_t>(end));
        parts.push_back(model_->motion->forward(motionBatch(slice)).to(torch::kFloat64));
    }
    if (parts.empty()) return torch::zeros({0, config_.embedDim}, torch::kFloat64);
    return torch::cat(parts, 0);
}

torch::Tensor TrainedEvaluator::embedTexts(const std::vector<const DatasetText*>& texts,
                                           int64_t batch) {
    torch::NoGradGuard noGrad;
    model_->eval();
    std::vector<torch::Tensor> parts;
    for (size_t begin = 0; begin < texts.size(); begin += static_cast<size_t>(batch)) {
        const size_t end = std::min(texts.size(), begin + static_cast<size_t>(batch));
        std::vector<const DatasetText*> slice(texts.begin() + static_cast<std::ptrdiff_t>(begin),
                                              texts.begin() + static_cast<std::ptrdiff_t>(end));
        parts.push_back(model_->text->forward(captionBatch(slice)).to(torch::kFloat64));
    }
    if (parts.empty()) return torch::zeros({0, config_.embedDim}, torch::kFloat64);
    return torch::cat(parts, 0);
}

void TrainedEvaluator::save(const std::filesystem::path& dir,
                            const nlohmann::json& training) const {
    std::filesystem::create_directories(dir);
    saveTensors(dir / "evaluator.safetensors", moduleState(*model_));
    writeFileAtomically(dir / "vocabulary.json", vocabulary_.toJson().dump(1));
    saveNormalizationStats(stats_, dir);
    const nlohmann::json manifest = {{"format", "come-evaluator"},
                                     {"version", 1},
                                     {"config", config_.toJson()},
                                     {"training", training}};
    // The manifest last: a directory with evaluator.json is complete.
    writeFileAtomically(dir / "evaluator.json", manifest.dump(2) + "\n");
}

TrainedEvaluator TrainedEvaluator::load(const std::filesystem::path& dir) {
    const auto manifestPath = dir / "evaluator.json";
    const nlohmann::json m = readJson(manifestPath);
    if (!m.is_object() || m.value("format", "") != "come-evaluator")
        throw std::runtime_error(manifestPath.string() +
                                 ": field \"format\" must be \"come-evaluator\"");
    if (!m.contains("version") || m.at("version") != 1)
        throw std::runtime_error(manifestPath.string() + ": field \"version\" must be 1");
    if (!m.contains("config"))
        throw std::runtime_error(manifestPath.string() + ": missing field \"config\"");
    const EvaluatorConfig config =
        EvaluatorConfig::fromJson(m.at("config"), manifestPath.string() + " config");
    const auto vocabPath = dir / "vocabulary.json";
    CaptionVocabulary vocab = CaptionVocabulary::fromJson(readJson(vocabPath), vocabPath.string());
    if (vocab.wordCount() != config.wordVocab || vocab.posCount() != config.posVocab)
        throw std::runtime_error(vocabPath.string() +
                                 ": vocabulary sizes differ from evaluator.json's config");
    TrainedEvaluator e(config, std::move(vocab),
                       loadNormalizationStats(dir / "Mean.npy", dir / "Std.npy"));
    const auto weights = dir / "evaluator.safetensors";
    loadModuleState(*e.model_, loadTensors(weights), weights.string());
    e.model_->eval();
    if (m.contains("training")) e.training_ = m.at("training");
    return e;
}

}  // namespace come::eval
