#include "runtime/random_model.hpp"

#include "model/student.hpp"
#include "tensor/module_state.hpp"
#include "text/default_text_encoder.hpp"
#include "text/default_text_model.hpp"

namespace come {

namespace {

const std::vector<std::string>& builtInCaptions() {
    static const std::vector<std::string> captions = {
        "a person walks forward",     "someone runs in a circle",
        "a man waves his right hand", "an elderly person slowly raises the left hand",
        "a person bows politely",     "someone kicks with the right leg",
        "a person dances happily"};
    return captions;
}

void perturb(torch::nn::Module& module, double scale) {
    torch::NoGradGuard noGrad;
    for (auto& p : module.parameters(true)) p.add_(torch::randn_like(p) * scale);
}

}  // namespace

ModelDirectoryContents makeRandomModel(const RandomModelOptions& options) {
    torch::manual_seed(options.seed);
    ModelDirectoryContents c;
    ModelManifest& m = c.manifest;
    m.name = "random-" + options.config;
    m.description = "random weights for integration tests; generates noise-like motion";
    m.config = model::modelConfigByName(options.config);
    // Integration models cover HumanML3D's whole length range.
    m.config.mocmae.maxFrames = kMaxFrames;
    m.config.ccdit.maxLatentTokens = kMaxFrames >> m.config.mocmae.downsampleLayers;
    model::validate(m.config);
    m.hasControlNet = options.withControlNet;
    m.schedule.numTrainTimesteps = m.config.ccdit.numTrainTimesteps;
    m.schedule.zeroTerminalSnr = m.config.ccdit.zeroTerminalSnr;
    m.latentStats.mean.assign(static_cast<size_t>(m.config.ccdit.latentDim), 0.0f);
    m.latentStats.std.assign(static_cast<size_t>(m.config.ccdit.latentDim), 1.0f);

    const auto& captions = options.captions.empty() ? builtInCaptions() : options.captions;
    m.examplePrompts.assign(captions.begin(),
                            captions.begin() + std::min<size_t>(3, captions.size()));
    text::WordVocabulary vocabulary = text::WordVocabulary::build(captions);
    text::DefaultTextConfig textConfig;
    textConfig.vocabSize = vocabulary.size();
    textConfig.width = m.config.ccdit.wordDim;
    textConfig.sentenceDim = m.config.ccdit.sentenceDim;
    textConfig.maxWords = std::min<int64_t>(textConfig.maxWords, m.config.ccdit.maxWords);
    textConfig.heads = m.config.ccdit.heads;
    textConfig.layers = 1;
    textConfig.mlpWidth = 2 * textConfig.width;
    textConfig.validate();
    m.textEncoder.kind = "default";
    m.textEncoder.config = textConfig.toJson();

    model::MoCmae mocmae(m.config.mocmae);
    model::Ccdit ccdit(m.config.ccdit);
    text::DefaultTextModel textModel(textConfig);
    perturb(*mocmae, 0.01);
    perturb(*ccdit, 0.02);
    c.mocmae = moduleState(*mocmae);
    c.ccdit = moduleState(*ccdit);
    c.textEncoder = moduleState(*textModel);
    if (options.withControlNet) {
        model::ControlNet controlnet = model::makeControlNet(ccdit, m.config.controlnet);
        perturb(*controlnet, 0.02);
        c.controlnet = moduleState(*controlnet);
    }
    if (options.withStudent) {
        m.student = StudentSpec{};
        model::Ccdit student(model::studentConfig(m.config.ccdit));
        perturb(*student, 0.02);
        c.student = moduleState(*student);
    }
    textModel->eval();
    c.captionIndex = CaptionIndex::build(text::DefaultTextEncoder(vocabulary, textModel),
                                         std::vector<std::string>(captions.begin(), captions.end()),
                                         defaultFamiliarSimilarity("default"));
    c.vocabulary = std::move(vocabulary);
    c.featureStats.mean.assign(kFeatureDim, 0.0f);
    c.featureStats.std.assign(kFeatureDim, 1.0f);
    c.modelCard = "# " + m.name +
                  "\n\nRandom weights for integration tests (`come make-random-model`). "
                  "It exercises every file and code path of a trained model and generates "
                  "meaningless motion.\n";
    return c;
}

}  // namespace come
