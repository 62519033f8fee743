#include "train/stages/packaging.hpp"

#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "come/skeleton/atomic_file.hpp"
#include "come/skeleton/progress.hpp"
#include "model/ccdit.hpp"
#include "tensor/module_state.hpp"
#include "train/stages/ccdit_stage.hpp"
#include "train/stages/motion_batches.hpp"
#include "train/stages/stage_config.hpp"
#include "train/stages/text_source.hpp"

namespace come::stages {

namespace fs = std::filesystem;

namespace {

// Steps, wall time and the last losses of a run, from its log.jsonl (bounded read).
struct RunSummary {
    int64_t steps = 0;
    double seconds = 0.0;
    std::string lastLine;
};

RunSummary summarizeRun(const fs::path& runDir) {
    RunSummary s;
    const fs::path log = runDir / "log.jsonl";
    if (!fs::exists(log)) return s;
    std::istringstream in(readFileLimited(log, size_t{256} << 20));
    std::string line, last;
    while (std::getline(in, line))
        if (!line.empty()) last = line;
    if (last.empty()) return s;
    try {
        const auto j = nlohmann::json::parse(last);
        s.steps = j.value("step", int64_t{0});
        s.seconds = j.value("elapsed_s", j.value("time", 0.0));
        s.lastLine = last;
    } catch (const nlohmann::json::exception& e) {
        throw std::runtime_error(log.string() + ": last line is not JSON: " + e.what());
    }
    return s;
}

std::string stageRow(const std::string& name, const fs::path& run) {
    if (isModelDirectory(run))
        return "| " + name + " | from the model `" + datasetName(run) + "` | | |\n";
    if (isSentenceEncoderFolder(run))
        return "| " + name + " | pretrained `" + run.filename().string() + "`, frozen | | |\n";
    if (fs::is_regular_file(run))
        return "| " + name + " | hybrid (`" + run.filename().string() +
               "`): the word encoder beside the pretrained sentence encoder, frozen | | |\n";
    const RunSummary s = summarizeRun(run);
    return "| " + name + " | " + std::to_string(s.steps) + " | " + formatDuration(s.seconds) +
           " | `" + s.lastLine + "` |\n";
}

// The card's words for the model's text encoder.
std::string textEncoderPhrase(const TextEncoderSpec& spec) {
    if (spec.kind == "sentence")
        return "the pretrained sentence encoder " + spec.config.value("name", std::string());
    if (spec.kind == "hybrid")
        return "the embedded word encoder beside the pretrained sentence encoder " +
               spec.config.at("sentence").value("name", std::string());
    return "embedded text encoder";
}

}  // namespace

std::shared_ptr<const CaptionIndex> trainingCaptionIndex(const MotionClips& data,
                                                         const text::TextEncoder& encoder,
                                                         const std::string& textEncoderKind) {
    return CaptionIndex::build(encoder, frequentCaptions(data, std::numeric_limits<size_t>::max()),
                               defaultFamiliarSimilarity(textEncoderKind));
}

ModelDirectoryContents packageContents(const PackageInputs& inputs) {
    FrozenMocmae mocmae = loadMocmaeRun(inputs.mocmaeRun);
    const TextSource text = loadTextSource(inputs.textRun);
    const nlohmann::json ccditStage = readRunStage(inputs.ccditRun, "ccdit");
    const std::string where = (inputs.ccditRun / "config.json").string();

    ModelDirectoryContents c;
    ModelManifest& m = c.manifest;
    m.config.mocmae = mocmae.config;
    m.config.ccdit = model::ccditConfigFromJson(ccditStage.at("model"), where + ": stage.model");
    m.schedule.numTrainTimesteps = m.config.ccdit.numTrainTimesteps;
    m.schedule.zeroTerminalSnr = m.config.ccdit.zeroTerminalSnr;
    try {
        m.latentStats.mean = ccditStage.at("latent_stats").at("mean").get<std::vector<float>>();
        m.latentStats.std = ccditStage.at("latent_stats").at("std").get<std::vector<float>>();
    } catch (const nlohmann::json::exception& e) {
        throw std::runtime_error(where + ": stage.latent_stats: " + e.what());
    }
    if (text.encoder->sentenceDim() != m.config.ccdit.sentenceDim ||
        text.encoder->wordDim() != m.config.ccdit.wordDim)
        throw std::runtime_error(inputs.textRun.string() +
                                 ": the text encoder is not the one the ccDIT run trained with");
    m.textEncoder = text.spec;
    c.vocabulary = text.vocabulary;
    c.textEncoder = text.weights;
    c.sentenceEncoderDir = text.sentenceEncoderDir;
    c.mocmae = moduleState(*mocmae.net);
    {
        model::Ccdit ccdit(m.config.ccdit);
        loadModuleState(*ccdit, loadRunWeights(inputs.ccditRun),
                        runWeightsPath(inputs.ccditRun).string());
        c.ccdit = moduleState(*ccdit);
    }
    if (inputs.controlnetRun) {
        const nlohmann::json stage = readRunStage(*inputs.controlnetRun, "controlnet");
        m.config.controlnet = model::controlNetConfigFromJson(
            stage.at("model"), (*inputs.controlnetRun / "config.json").string() + ": stage.model");
        m.hasControlNet = true;
        for (const auto& [name, t] : loadRunWeights(*inputs.controlnetRun))
            c.controlnet.emplace_back(name, t);
    }
    model::validate(m.config);
    c.featureStats =
        loadNormalizationStats(inputs.mocmaeRun / "Mean.npy", inputs.mocmaeRun / "Std.npy");
    const MotionClips data = loadMotionClips(inputs.data, "train");
    m.examplePrompts = frequentCaptions(data, 8);
    c.captionIndex = trainingCaptionIndex(data, *text.encoder, text.spec.kind);
    m.name = "come-" + ccditStage.value("base", std::string("custom"));
    // Shipped files name the dataset, never the folder of the machine that trained them.
    const std::string dataName = datasetName(inputs.data);
    m.description = "COME text-to-motion model trained on " + std::to_string(data.size()) +
                    " clips of the dataset '" + dataName + "'";
    c.storeHalf = inputs.storeHalf;

    std::string card = "# " + m.name + "\n\n";
    card += "COME (MoCMAE + " + textEncoderPhrase(m.textEncoder) +
            " + ccDIT) trained with `come train`.\n\n";
    card += "## Data\n\nDataset: `" + dataName + "` (" + std::to_string(data.size()) +
            " training clips). State its source and licence here "
            "(the Bandai Namco Research Motion Dataset is CC BY-NC 4.0: non-commercial use).\n\n";
    card += "## Training\n\n| stage | steps | time | last log record |\n|---|---|---|---|\n";
    card += stageRow("MoCMAE", inputs.mocmaeRun) + stageRow("text encoder", inputs.textRun) +
            stageRow("ccDIT", inputs.ccditRun);
    if (inputs.controlnetRun) card += stageRow("ControlNet", *inputs.controlnetRun);
    card += "\n## Example prompts\n\n";
    for (const auto& p : m.examplePrompts) card += "- " + p + "\n";
    card += "\n## Configuration\n\n```json\n" + model::toJson(m.config).dump(2) + "\n```\n";
    card += "\n## Evaluation\n\n(Add the tables `come eval` prints.)\n";
    c.modelCard = card;
    return c;
}

void packageModel(const PackageInputs& inputs, const fs::path& outDir) {
    writeModelDirectory(outDir, packageContents(inputs));
}

}  // namespace come::stages
