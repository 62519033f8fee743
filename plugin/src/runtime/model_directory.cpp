#include "runtime/model_directory.hpp"

#include <cmath>
#include <set>
#include <stdexcept>

#include "come/skeleton/atomic_file.hpp"
#include "come/skeleton/json_fields.hpp"
#include "diffusion/cancelled.hpp"
#include "model/student.hpp"
#include "tensor/module_state.hpp"
#include "tensor/row_quantization.hpp"
#include "text/clip_text_encoder.hpp"
#include "text/default_text_encoder.hpp"
#include "text/hybrid_text_encoder.hpp"
#include "text/sentence_encoder.hpp"

namespace come {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr size_t kMaxManifestBytes = 4 << 20;
constexpr size_t kMaxWeightsBytes = size_t(2) << 30;

[[noreturn]] void fail(const std::string& source, const std::string& message) {
    throw std::runtime_error(source + ": " + message);
}

// Manifest fields are strict: every key known, every value of the right type.
void requireKeys(const json& object, const std::set<std::string>& allowed,
                 const std::string& where) {
    if (!object.is_object()) fail(where, "must be a JSON object");
    for (const auto& item : object.items())
        if (!allowed.count(item.key())) fail(where, "unknown field '" + item.key() + "'");
}

template <typename T>
T field(const json& object, const std::string& key, const std::string& where) {
    auto it = object.find(key);
    if (it == object.end()) fail(where, "missing field '" + key + "'");
    try {
        return it->get<T>();
    } catch (const json::exception&) {
        fail(where, "field '" + key + "' has the wrong type");
    }
}

json scheduleToJson(const diffusion::NoiseScheduleConfig& s) {
    return {{"num_train_timesteps", s.numTrainTimesteps},
            {"beta_start", s.betaStart},
            {"beta_end", s.betaEnd},
            {"beta_schedule", diffusion::betaScheduleName(s.betaSchedule)},
            {"zero_terminal_snr", s.zeroTerminalSnr}};
}

diffusion::NoiseScheduleConfig scheduleFromJson(const json& j, const std::string& where) {
    requireKeys(
        j, {"num_train_timesteps", "beta_start", "beta_end", "beta_schedule", "zero_terminal_snr"},
        where);
    diffusion::NoiseScheduleConfig s;
    s.numTrainTimesteps = field<int64_t>(j, "num_train_timesteps", where);
    s.betaStart = field<double>(j, "beta_start", where);
    s.betaEnd = field<double>(j, "beta_end", where);
    try {
        s.betaSchedule =
            diffusion::parseBetaSchedule(field<std::string>(j, "beta_schedule", where));
    } catch (const std::exception& e) {
        fail(where, e.what());
    }
    s.zeroTerminalSnr = field<bool>(j, "zero_terminal_snr", where);
    try {
        s.validate();
    } catch (const std::exception& e) {
        fail(where, e.what());
    }
    return s;
}

std::vector<float> floatVector(const json& j, const std::string& key, size_t size,
                               const std::string& where) {
    auto values = field<std::vector<double>>(j, key, where);
    if (values.size() != size)
        fail(where, "'" + key + "' has " + std::to_string(values.size()) + " values, expected " +
                        std::to_string(size));
    std::vector<float> out;
    for (double v : values) {
        if (!std::isfinite(v)) fail(where, "'" + key + "' holds a non-finite value");
        out.push_back(static_cast<float>(v));
    }
    return out;
}

text::ClipTextConfig clipConfigFromJson(const json& j, const std::string& where) {
    requireKeys(j, {"width", "layers", "heads", "context_length", "vocab_size", "embed_dim"},
                where);
    text::ClipTextConfig c;
    c.width = field<int64_t>(j, "width", where);
    c.layers = field<int64_t>(j, "layers", where);
    c.heads = field<int64_t>(j, "heads", where);
    c.contextLength = field<int64_t>(j, "context_length", where);
    c.vocabSize = field<int64_t>(j, "vocab_size", where);
    c.embedDim = field<int64_t>(j, "embed_dim", where);
    try {
        c.validate();
    } catch (const std::exception& e) {
        fail(where, e.what());
    }
    return c;
}

fs::path resolve(const fs::path& dir, const std::string& file) {
    const fs::path p(file);
    return p.is_absolute() ? p : dir / p;
}

std::map<std::string, torch::Tensor> loadWeights(const fs::path& path) {
    if (!fs::exists(path)) throw std::runtime_error(path.string() + ": missing");
    // Half-precision and int8-with-row-scales storage are widened to float32 here.
    return dequantizeRows(loadTensors(path, /*widenToFloat32=*/true), path.string());
}

}  // namespace

std::string sentenceEncoderFolder(const json& config, const std::string& where) {
    requireKeys(config, {"name", "package", "files"}, where);
    const auto files = field<std::string>(config, "files", where);
    field<std::string>(config, "name", where);
    field<std::string>(config, "package", where);
    // Inside the model directory, so that a copied folder is a complete model.
    const fs::path p(files);
    if (files.empty() || p.is_absolute() || p.has_root_name())
        fail(where, "'files' must be a folder inside the model directory");
    for (const auto& part : p)
        if (part == "..") fail(where, "'files' must be a folder inside the model directory");
    return files;
}

namespace {

json studentToJson(const StudentSpec& s) {
    return {{"kind", "lcm"},
            {"consistency_interval", s.consistencyInterval},
            {"guidance_range", {s.guidanceMin, s.guidanceMax}},
            {"default_steps", s.defaultSteps}};
}

StudentSpec studentFromJson(const json& j, int64_t numTrainTimesteps, const std::string& where) {
    requireKeys(j, {"kind", "consistency_interval", "guidance_range", "default_steps"}, where);
    if (field<std::string>(j, "kind", where) != "lcm") fail(where, "kind is not \"lcm\"");
    StudentSpec s;
    s.consistencyInterval = field<int64_t>(j, "consistency_interval", where);
    if (s.consistencyInterval < 1 || s.consistencyInterval > numTrainTimesteps ||
        numTrainTimesteps % s.consistencyInterval != 0)
        fail(where, "consistency_interval must divide the schedule's " +
                        std::to_string(numTrainTimesteps) + " timesteps");
    const auto range = field<std::vector<double>>(j, "guidance_range", where);
    if (range.size() != 2 || !(range[0] >= 0.0 && range[0] <= range[1] && range[1] <= 100.0))
        fail(where, "guidance_range must be [min, max] within [0, 100]");
    s.guidanceMin = range[0];
    s.guidanceMax = range[1];
    s.defaultSteps = field<int>(j, "default_steps", where);
    if (s.defaultSteps < 1 || s.defaultSteps > s.gridPoints(numTrainTimesteps))
        fail(where, "default_steps must be within the consistency grid");
    return s;
}

}  // namespace

json manifestToJson(const ModelManifest& m) {
    json text = {{"kind", m.textEncoder.kind}, {"config", m.textEncoder.config}};
    if (m.textEncoder.kind == "clip") text["clip_merges"] = m.textEncoder.clipMerges;
    json out = {{"format", "come-model"},
                {"format_version", kModelFormatVersion},
                {"name", m.name},
                {"description", m.description},
                {"model", model::toJson(m.config)},
                {"has_controlnet", m.hasControlNet},
                {"text_encoder", text},
                {"schedule", scheduleToJson(m.schedule)},
                {"latent_stats", {{"mean", m.latentStats.mean}, {"std", m.latentStats.std}}},
                {"example_prompts", m.examplePrompts}};
    if (m.student) out["student"] = studentToJson(*m.student);
    return out;
}

ModelManifest manifestFromJson(const json& j, const std::string& source) {
    requireKeys(j,
                {"format", "format_version", "name", "description", "model", "has_controlnet",
                 "student", "text_encoder", "schedule", "latent_stats", "example_prompts"},
                source);
    if (field<std::string>(j, "format", source) != "come-model")
        fail(source, "field 'format' is not \"come-model\"");
    const int version = field<int>(j, "format_version", source);
    if (version != kModelFormatVersion)
        fail(source, "format_version " + std::to_string(version) +
                         " is not supported (this build reads " +
                         std::to_string(kModelFormatVersion) + ")");
    ModelManifest m;
    m.name = field<std::string>(j, "name", source);
    m.description = field<std::string>(j, "description", source);
    try {
        m.config = model::modelConfigFromJson(j.at("model"), source + ": model");
        model::validate(m.config);
    } catch (const json::exception& e) {
        fail(source, std::string("model: ") + e.what());
    }
    m.hasControlNet = field<bool>(j, "has_controlnet", source);

    const std::string textWhere = source + ": text_encoder";
    const json& text = j.at("text_encoder");
    requireKeys(text, {"kind", "config", "clip_merges"}, textWhere);
    m.textEncoder.kind = field<std::string>(text, "kind", textWhere);
    m.textEncoder.config = field<json>(text, "config", textWhere);
    if (m.textEncoder.kind == "clip")
        m.textEncoder.clipMerges = field<std::string>(text, "clip_merges", textWhere);
    else if (m.textEncoder.kind == "sentence")
        sentenceEncoderFolder(m.textEncoder.config, textWhere + ".config");
    else if (m.textEncoder.kind == "hybrid") {
        const std::string where = textWhere + ".config";
        requireKeys(m.textEncoder.config, {"words", "sentence"}, where);
        if (!field<json>(m.textEncoder.config, "words", where).is_object())
            fail(where, "'words' must be a JSON object");
        sentenceEncoderFolder(field<json>(m.textEncoder.config, "sentence", where),
                              where + ".sentence");
    } else if (m.textEncoder.kind != "default")
        fail(textWhere, "kind '" + m.textEncoder.kind +
                            "' is not \"default\", \"sentence\", \"hybrid\" or \"clip\"");

    m.schedule = scheduleFromJson(j.at("schedule"), source + ": schedule");
    if (m.schedule.numTrainTimesteps != m.config.ccdit.numTrainTimesteps)
        fail(source, "schedule.num_train_timesteps differs from model.ccdit's");
    if (m.config.ccdit.guidanceInput)
        fail(source,
             "model.ccdit.guidanceInput: the ccDIT is the teacher (a student is 'student')");
    if (j.contains("student"))
        m.student =
            studentFromJson(j.at("student"), m.schedule.numTrainTimesteps, source + ": student");

    const std::string latentWhere = source + ": latent_stats";
    const json& latent = j.at("latent_stats");
    requireKeys(latent, {"mean", "std"}, latentWhere);
    const auto channels = static_cast<size_t>(m.config.ccdit.latentDim);
    m.latentStats.mean = floatVector(latent, "mean", channels, latentWhere);
    m.latentStats.std = floatVector(latent, "std", channels, latentWhere);
    for (float s : m.latentStats.std)
        if (!(s > 0.0f)) fail(latentWhere, "'std' values must be positive");

    m.examplePrompts = field<std::vector<std::string>>(j, "example_prompts", source);
    if (m.examplePrompts.size() > 1000) fail(source, "too many example_prompts");
    return m;
}

namespace {

// The embedded word-vocabulary encoder (kind "default", or the hybrid's word half).
std::shared_ptr<const text::TextEncoder> loadWordEncoder(const fs::path& dir, const json& config,
                                                         const std::string& where) {
    auto vocabulary = text::WordVocabulary::load(dir / "vocabulary.json");
    auto textConfig = text::DefaultTextConfig::fromJson(config, where);
    if (textConfig.vocabSize != vocabulary.size())
        fail(where, "vocab_size " + std::to_string(textConfig.vocabSize) +
                        " differs from vocabulary.json's " + std::to_string(vocabulary.size()));
    text::DefaultTextModel textModel(textConfig);
    text::loadDefaultTextState(textModel, loadWeights(dir / "text_encoder.safetensors"),
                               (dir / "text_encoder.safetensors").string());
    textModel->eval();
    return std::make_shared<text::DefaultTextEncoder>(std::move(vocabulary), textModel);
}

// The pretrained sentence encoder's own folder inside the model (kind "sentence", or the
// hybrid's sentence half).
std::shared_ptr<const text::TextEncoder> loadSentenceEncoder(const fs::path& dir,
                                                             const json& config,
                                                             const std::string& where) {
    const fs::path folder = dir / sentenceEncoderFolder(config, where);
    if (!fs::is_directory(folder))
        fail(folder.string(),
             "the sentence encoder's files are missing (tools/setup.sh fetches the pinned " +
                 config.at("package").get<std::string>() +
                 " package into the default model; a model packaged elsewhere carries them)");
    return text::SentenceEncoder::load(folder);
}

}  // namespace

bool isModelDirectory(const fs::path& dir) {
    return fs::is_regular_file(dir / "model.json");
}

LoadedModel loadModelDirectory(const fs::path& dir,
                               const std::function<bool(int done, int total)>& progress,
                               const ComputePlacement& placement) {
    if (!fs::is_directory(dir)) throw std::runtime_error(dir.string() + ": not a model directory");
    int done = 0, total = 6;
    const auto loaded = [&] {
        if (progress && !progress(++done, total)) throw diffusion::Cancelled("model load aborted");
    };
    LoadedModel out;
    out.dir = dir;
    const fs::path manifestPath = dir / "model.json";
    // Strict: bounded nesting, duplicate keys refused, and every nlohmann error (a number such
    // as 1e400 is out_of_range, not parse_error) reported as a runtime_error naming the file.
    const json manifestJson = json_fields::parseStrict(
        readFileLimited(manifestPath, kMaxManifestBytes), manifestPath.string(), 16);
    out.manifest = manifestFromJson(manifestJson, manifestPath.string());
    const ModelManifest& m = out.manifest;
    if (!m.hasControlNet) --total;
    if (m.student) ++total;
    loaded();

    out.mocmae = model::MoCmae(m.config.mocmae);
    loadModuleState(*out.mocmae, loadWeights(dir / "mocmae.safetensors"),
                    (dir / "mocmae.safetensors").string());
    out.mocmae->eval();
    loaded();
    out.ccdit = model::Ccdit(m.config.ccdit);
    loadModuleState(*out.ccdit, loadWeights(dir / "ccdit.safetensors"),
                    (dir / "ccdit.safetensors").string());
    out.ccdit->eval();
    loaded();
    if (m.hasControlNet) {
        out.controlnet = model::ControlNet(m.config.ccdit, m.config.controlnet);
        loadModuleState(*out.controlnet, loadWeights(dir / "controlnet.safetensors"),
                        (dir / "controlnet.safetensors").string());
        out.controlnet->eval();
        loaded();
    }
    if (m.student) {
        out.student = model::Ccdit(model::studentConfig(m.config.ccdit));
        loadModuleState(*out.student, loadWeights(dir / kStudentWeights),
                        (dir / kStudentWeights).string());
        out.student->eval();
        loaded();
    }

    const std::string textWhere = manifestPath.string() + ": text_encoder.config";
    if (m.textEncoder.kind == "default") {
        out.textEncoder = loadWordEncoder(dir, m.textEncoder.config, textWhere);
    } else if (m.textEncoder.kind == "sentence") {
        out.textEncoder = loadSentenceEncoder(dir, m.textEncoder.config, textWhere);
    } else if (m.textEncoder.kind == "hybrid") {
        out.textEncoder = std::make_shared<text::HybridTextEncoder>(
            loadWordEncoder(dir, m.textEncoder.config.at("words"), textWhere + ".words"),
            loadSentenceEncoder(dir, m.textEncoder.config.at("sentence"), textWhere + ".sentence"));
    } else {
        const auto config = clipConfigFromJson(m.textEncoder.config, textWhere);
        out.textEncoder = text::ClipTextEncoder::load(resolve(dir, m.textEncoder.clipMerges),
                                                      dir / "clip_text.safetensors", config);
    }
    if (out.textEncoder->sentenceDim() != m.config.ccdit.sentenceDim ||
        out.textEncoder->wordDim() != m.config.ccdit.wordDim)
        fail(manifestPath.string(),
             "the text encoder's sentence/word sizes differ from ccdit's "
             "sentenceDim/wordDim");
    loaded();

    out.captionIndex = CaptionIndex::load(dir, out.textEncoder->familiarityEncoder().sentenceDim());
    out.featureStats = loadNormalizationStats(dir / "Mean.npy", dir / "Std.npy");
    placeModel(out, placement);
    loaded();
    return out;
}

void placeModel(LoadedModel& model, const ComputePlacement& placement) {
    if (placement.dtype != torch::kFloat32 && placement.dtype != torch::kFloat16 &&
        placement.dtype != torch::kBFloat16)
        throw std::invalid_argument(
            "placeModel: the precision must be float32, float16 or bfloat16");
    // The decoder runs once per clip and its root integration accumulates over 196 frames:
    // float32 everywhere. The diffusion networks run every step: the chosen precision.
    model.mocmae->to(placement.device, torch::kFloat32);
    model.ccdit->to(placement.device, placement.dtype);
    if (model.controlnet) model.controlnet->to(placement.device, placement.dtype);
    if (model.student) model.student->to(placement.device, placement.dtype);
    model.placement = placement;
}

void writeModelDirectory(const fs::path& dir, const ModelDirectoryContents& c) {
    const std::string& kind = c.manifest.textEncoder.kind;
    const bool sentence = kind == "sentence" || kind == "hybrid";
    const bool words = kind == "default" || kind == "hybrid";
    if (c.mocmae.empty() || c.ccdit.empty() || (c.textEncoder.empty() && kind != "sentence"))
        throw std::invalid_argument(
            "writeModelDirectory: mocmae, ccdit and text encoder weights are required");
    if (sentence && !fs::is_directory(c.sentenceEncoderDir))
        throw std::invalid_argument("writeModelDirectory: no sentence encoder folder");
    if (c.manifest.hasControlNet != !c.controlnet.empty())
        throw std::invalid_argument(
            "writeModelDirectory: has_controlnet disagrees with the weights given");
    if (c.manifest.student.has_value() != !c.student.empty())
        throw std::invalid_argument(
            "writeModelDirectory: student disagrees with the weights given");
    // A previous model is replaced only once the new one is complete.
    replaceDirectoryAtomically(dir, [&](const fs::path& tmp) {
        const std::map<std::string, std::string> meta = {{"format", "come-model"}};
        saveTensors(tmp / "mocmae.safetensors", c.mocmae, meta, c.storeHalf);
        saveTensors(tmp / "ccdit.safetensors", c.ccdit, meta, c.storeHalf);
        if (c.manifest.hasControlNet)
            saveTensors(tmp / "controlnet.safetensors", c.controlnet, meta, c.storeHalf);
        if (c.manifest.student) saveTensors(tmp / kStudentWeights, c.student, meta, c.storeHalf);
        if (words) {
            if (!c.vocabulary) throw std::invalid_argument("writeModelDirectory: no vocabulary");
            saveTensors(tmp / "text_encoder.safetensors", c.textEncoder, meta, c.storeHalf);
            c.vocabulary->save(tmp / "vocabulary.json");
        }
        if (sentence) {
            // The pretrained encoder travels with the model (a copy is a complete model).
            const json& config = kind == "hybrid" ? c.manifest.textEncoder.config.at("sentence")
                                                  : c.manifest.textEncoder.config;
            fs::copy(c.sentenceEncoderDir, tmp / sentenceEncoderFolder(config, "text_encoder"),
                     fs::copy_options::recursive);
        }
        if (kind == "clip")
            saveTensors(tmp / "clip_text.safetensors", c.textEncoder, meta, c.storeHalf);
        saveNormalizationStats(c.featureStats, tmp);
        if (c.captionIndex) c.captionIndex->save(tmp);
        writeFileAtomically(tmp / "MODEL_CARD.md", c.modelCard);
        writeFileAtomically(tmp / "model.json", manifestToJson(c.manifest).dump(2) + "\n");
    });
}

}  // namespace come
