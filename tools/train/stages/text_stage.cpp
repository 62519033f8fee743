#include "train/stages/text_stage.hpp"

#include <algorithm>
#include <stdexcept>

#include "come/skeleton/progress.hpp"
#include "tensor/module_state.hpp"
#include "train/stages/motion_batches.hpp"
#include "train/stages/stage_config.hpp"

namespace come::stages {

namespace fs = std::filesystem;

namespace {

// The model being trained: the text network plus the motion head that maps a pooled MoCMAE
// latent into the sentence space (only "text." is shipped).
struct TextAlignImpl : torch::nn::Module {
    TextAlignImpl(const text::DefaultTextConfig& config, int64_t latentDim, int64_t headWidth)
        : text(register_module("text", text::DefaultTextModel(config))),
          head1(register_module("motion_head1", torch::nn::Linear(latentDim, headWidth))),
          head2(register_module("motion_head2", torch::nn::Linear(headWidth, config.sentenceDim))) {
    }
    torch::Tensor motion(const torch::Tensor& pooled) { return head2(torch::gelu(head1(pooled))); }
    text::DefaultTextModel text;
    torch::nn::Linear head1, head2;
};
TORCH_MODULE(TextAlign);

train::TrainConfig textTrainDefaults(const std::string& base) {
    train::TrainConfig t;
    t.lr = 3e-4;
    t.batchSize = 128;
    t.warmupSteps = 200;
    t.steps = 4000;
    t.valEvery = 500;
    t.checkpointEvery = 500;
    if (base == "tiny") {
        t.batchSize = 4;
        t.warmupSteps = 5;
        t.steps = 40;
        t.lr = 1e-3;
        t.valEvery = 20;
        t.checkpointEvery = 20;
        t.logEvery = 5;
    }
    return t;
}

// Masked mean of the MoCMAE latent over the valid tokens of each clip: (B, C).
torch::Tensor pooledLatents(FrozenMocmae& mocmae, const MotionClips& data) {
    torch::NoGradGuard noGrad;
    const int multiple = 1 << mocmae.config.downsampleLayers;
    std::vector<torch::Tensor> out;
    ProgressBar bar("encode clips", data.size());
    for (int64_t begin = 0; begin < data.size(); begin += 32) {
        std::vector<int64_t> idx;
        for (int64_t i = begin; i < std::min(data.size(), begin + 32); ++i) idx.push_back(i);
        const MotionBatch b =
            evaluationBatch(data, idx, static_cast<int>(mocmae.config.maxFrames), multiple);
        const auto enc = mocmae.net->encode(b.x, b.frameMask);
        const auto m = enc.latentMask.unsqueeze(-1).to(enc.mean.dtype());
        out.push_back((enc.mean * m).sum(1) / m.sum(1).clamp_min(1.0));
        bar.update(begin + static_cast<int64_t>(idx.size()));
    }
    bar.finish();
    return torch::cat(out, 0);
}

// Symmetric InfoNCE between sentence and motion embeddings; pairs with identical captions are
// not negatives of each other.
torch::Tensor symmetricInfoNce(const torch::Tensor& textEmb, const torch::Tensor& motionEmb,
                               const std::vector<std::string>& captions, double temperature) {
    const auto a = torch::nn::functional::normalize(
        textEmb, torch::nn::functional::NormalizeFuncOptions().dim(1));
    const auto b = torch::nn::functional::normalize(
        motionEmb, torch::nn::functional::NormalizeFuncOptions().dim(1));
    auto logits = torch::matmul(a, b.t()) / temperature;
    const int64_t n = static_cast<int64_t>(captions.size());
    auto same = torch::zeros({n, n}, torch::kBool);
    auto flags = same.accessor<bool, 2>();
    for (int64_t i = 0; i < n; ++i)
        for (int64_t j = 0; j < n; ++j)
            flags[i][j] = i != j && captions[size_t(i)] == captions[size_t(j)];
    logits = logits.masked_fill(same.to(logits.device()), -1e9);
    const auto target =
        torch::arange(n, torch::TensorOptions().dtype(torch::kLong).device(logits.device()));
    return 0.5 * (torch::nn::functional::cross_entropy(logits, target) +
                  torch::nn::functional::cross_entropy(logits.t(), target));
}

}  // namespace

nlohmann::json TextStageConfig::toJson() const {
    return {{"stage", "text"},
            {"base", base},
            {"text", text.toJson()},
            {"train", train.toJson()},
            {"temperature", temperature},
            {"min_word_count", minWordCount},
            {"motion_head_width", motionHeadWidth}};
}

TextStageConfig TextStageConfig::byName(const std::string& name) {
    model::modelConfigByName(name);  // validates the name
    TextStageConfig c;
    c.base = name;
    c.train = textTrainDefaults(name);
    if (name == "tiny") {
        c.text.width = 32;
        c.text.layers = 1;
        c.text.heads = 2;
        c.text.mlpWidth = 64;
        c.text.maxWords = 16;
        c.text.sentenceDim = 32;
        c.motionHeadWidth = 32;
    } else if (name == "paper") {
        c.text.width = 512;
        c.text.layers = 6;
        c.text.heads = 8;
        c.text.mlpWidth = 2048;
        c.text.maxWords = 77;
        c.text.sentenceDim = 512;
        c.motionHeadWidth = 512;
    }
    return c;
}

TextStageConfig TextStageConfig::fromJson(const nlohmann::json& json, const std::string& source) {
    requireKnownKeys(
        json,
        {"stage", "base", "text", "train", "temperature", "min_word_count", "motion_head_width"},
        source);
    TextStageConfig c = byName(stageBase(json, "text", source));
    nlohmann::json textJson =
        mergeOverrides(c.text.toJson(), json.value("text", nlohmann::json()), source + ": text");
    if (!textJson.contains("vocab_size") || textJson["vocab_size"] == 0)
        textJson["vocab_size"] = text::WordVocabulary::kNumSpecial + 1;  // set from the data later
    c.text = text::DefaultTextConfig::fromJson(textJson, source + ": text");
    c.train = mergedTrainConfig(c.train, json, source);
    try {
        c.temperature = json.value("temperature", c.temperature);
        c.minWordCount = json.value("min_word_count", c.minWordCount);
        c.motionHeadWidth = json.value("motion_head_width", c.motionHeadWidth);
    } catch (const nlohmann::json::exception& e) {
        throw std::runtime_error(source + ": " + e.what());
    }
    if (!(c.temperature > 0.0 && c.temperature <= 10.0))
        throw std::runtime_error(source + ": temperature: must be in (0, 10]");
    if (c.minWordCount < 1 || c.minWordCount > 1000000)
        throw std::runtime_error(source + ": min_word_count: must be in 1..1000000");
    if (c.motionHeadWidth < 1 || c.motionHeadWidth > 8192)
        throw std::runtime_error(source + ": motion_head_width: must be in 1..8192");
    c.train.validate();
    return c;
}

StageResult trainTextEncoder(const TextStageConfig& configIn, const fs::path& mocmaeRun,
                             const StageOptions& options) {
    TextStageConfig config = configIn;
    applyOverrides(config.train, options);
    const MotionClips data = loadMotionClips(options.data, "train");
    FrozenMocmae mocmae = loadMocmaeRun(mocmaeRun);

    // Only captioned clips take part; the vocabulary comes from all their captions.
    std::vector<int64_t> captioned;
    std::vector<std::string> allCaptions;
    for (int64_t i = 0; i < data.size(); ++i) {
        if (!data.captions[size_t(i)].empty()) captioned.push_back(i);
        for (const auto& c : data.captions[size_t(i)]) allCaptions.push_back(c);
    }
    if (captioned.size() < 2)
        throw std::runtime_error(options.data.string() +
                                 ": the text encoder needs at least 2 captioned training clips");
    text::WordVocabulary vocabulary = text::WordVocabulary::build(allCaptions, config.minWordCount);
    config.text.vocabSize = vocabulary.size();
    config.text.validate();
    const torch::Tensor pooled = pooledLatents(mocmae, data);

    train::seedEverything(config.train.seed);
    TextAlign net(config.text, mocmae.config.latentDim, config.motionHeadWidth);
    const text::DefaultTextEncoder tokenizer(vocabulary, net->text);
    fs::create_directories(options.out);
    vocabulary.save(options.out / "vocabulary.json");

    train::Trainer trainer(config.train, *net, options.out);
    nlohmann::json stage = config.toJson();
    stage["mocmae_run"] = fs::absolute(mocmaeRun).string();
    trainer.setStageConfig(stage);
    trainer.setDatasetSize(static_cast<int64_t>(captioned.size()));
    trainer.onStep([&](train::StepContext& ctx) {
        std::vector<int64_t> clips;
        for (int64_t i : ctx.indices) clips.push_back(captioned[size_t(i)]);
        // The caption of each clip is drawn from the same per-position stream as its crop.
        const MotionBatch b = trainingBatch(data, clips, ctx.seed, ctx.step, ctx.shardBegin,
                                            static_cast<int>(mocmae.config.maxFrames), 4);
        const auto prepared = tokenizer.prepare(b.captions);
        const auto out =
            net->text->forward(prepared.ids.to(ctx.device), prepared.mask.to(ctx.device));
        const auto index = torch::tensor(clips, torch::kLong);
        const auto motion = net->motion(pooled.index_select(0, index).to(ctx.device));
        const auto loss = symmetricInfoNce(out.sentence, motion, b.captions, config.temperature);
        return train::Losses{{"loss", loss}};
    });
    trainer.onValidate([&](const train::ValContext& ctx) {
        // Text-to-motion retrieval on (up to 256) training clips with their first caption:
        // top-1 accuracy among the clips of distinct captions, and the loss.
        std::vector<int64_t> clips;
        std::vector<std::string> captions;
        for (size_t i = 0; i < captioned.size() && clips.size() < 256; ++i) {
            const auto& c = data.captions[size_t(captioned[i])].front();
            if (std::find(captions.begin(), captions.end(), c) != captions.end()) continue;
            clips.push_back(captioned[i]);
            captions.push_back(c);
        }
        const auto prepared = tokenizer.prepare(captions);
        const auto out =
            net->text->forward(prepared.ids.to(ctx.device), prepared.mask.to(ctx.device));
        const auto motion =
            net->motion(pooled.index_select(0, torch::tensor(clips, torch::kLong)).to(ctx.device));
        const double loss =
            symmetricInfoNce(out.sentence, motion, captions, config.temperature).item<double>();
        const auto sim =
            torch::matmul(torch::nn::functional::normalize(
                              out.sentence, torch::nn::functional::NormalizeFuncOptions().dim(1)),
                          torch::nn::functional::normalize(
                              motion, torch::nn::functional::NormalizeFuncOptions().dim(1))
                              .t());
        const auto hits =
            (sim.argmax(1).cpu() == torch::arange(int64_t(clips.size()))).to(torch::kFloat);
        return train::Values{{"loss", loss}, {"top1", hits.mean().item<double>()}};
    });

    StageResult result;
    result.clips = static_cast<int64_t>(captioned.size());
    result.run = trainer.run({options.resume, options.maxStepsThisRun});
    if (!result.run.stoppedEarly && trainer.distributed().isMain())
        saveTensors(runWeightsPath(options.out), trainer.modelTensors(true),
                    {{"stage", "text"}, {"steps", std::to_string(result.run.endStep)}});
    return result;
}

FrozenTextEncoder loadTextRun(const fs::path& runDir) {
    const nlohmann::json stage = readRunStage(runDir, "text");
    FrozenTextEncoder out;
    out.config = text::DefaultTextConfig::fromJson(stage.at("text"),
                                                   (runDir / "config.json").string() + ": text");
    text::WordVocabulary vocabulary = text::WordVocabulary::load(runDir / "vocabulary.json");
    if (vocabulary.size() != out.config.vocabSize)
        throw std::runtime_error(runDir.string() +
                                 ": vocabulary.json does not match the run's "
                                 "vocab_size");
    text::DefaultTextModel model(out.config);
    const auto all = loadRunWeights(runDir);
    std::map<std::string, torch::Tensor> textOnly;
    for (const auto& [name, t] : all)
        if (name.compare(0, 5, "text.") == 0) textOnly[name.substr(5)] = t;
    text::loadDefaultTextState(model, textOnly, runWeightsPath(runDir).string());
    model->eval();
    for (auto& p : model->parameters()) p.set_requires_grad(false);
    out.weights = moduleState(*model);
    out.encoder = std::make_shared<text::DefaultTextEncoder>(std::move(vocabulary), model);
    return out;
}

}  // namespace come::stages
