#include "model/config.hpp"

#include "come/skeleton/atomic_file.hpp"

#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

namespace come::model {
namespace {

// One list of fields per struct, walked by both the writer and the reader, so the two can never
// disagree about names.
template <class Config, class Visitor>
void visitFields(Config& c, Visitor&& v) {
    if constexpr (std::is_same_v<std::remove_const_t<Config>, MoCmaeConfig>) {
        v("inputDim", c.inputDim);
        v("maxFrames", c.maxFrames);
        v("width", c.width);
        v("latentDim", c.latentDim);
        v("downsampleLayers", c.downsampleLayers);
        v("resBlocksPerStage", c.resBlocksPerStage);
        v("dilationGrowth", c.dilationGrowth);
        v("encoderTransformerLayers", c.encoderTransformerLayers);
        v("decoderTransformerLayers", c.decoderTransformerLayers);
        v("heads", c.heads);
        v("ffMultiplier", c.ffMultiplier);
        v("dropout", c.dropout);
        v("useMasking", c.useMasking);
        v("maskRatio", c.maskRatio);
        v("maskedReconstructionWeight", c.maskedReconstructionWeight);
        v("useContrastive", c.useContrastive);
        v("contrastiveWeight", c.contrastiveWeight);
        v("temperature", c.temperature);
        v("velocityWeight", c.velocityWeight);
        v("smoothL1Beta", c.smoothL1Beta);
        v("variational", c.variational);
        v("klWeight", c.klWeight);
    } else if constexpr (std::is_same_v<std::remove_const_t<Config>, CcditConfig>) {
        v("latentDim", c.latentDim);
        v("maxLatentTokens", c.maxLatentTokens);
        v("width", c.width);
        v("depth", c.depth);
        v("heads", c.heads);
        v("mlpMultiplier", c.mlpMultiplier);
        v("dropout", c.dropout);
        v("positionEmbedding", c.positionEmbedding);
        v("timestepFrequencyDim", c.timestepFrequencyDim);
        v("numTrainTimesteps", c.numTrainTimesteps);
        v("sentenceDim", c.sentenceDim);
        v("wordDim", c.wordDim);
        v("maxWords", c.maxWords);
        v("useSentence", c.useSentence);
        v("useWordCrossAttention", c.useWordCrossAttention);
        v("useSkip", c.useSkip);
        v("blockType", c.blockType);
        v("target", c.target);
        v("zeroTerminalSnr", c.zeroTerminalSnr);
        v("useStableMinSnr", c.useStableMinSnr);
        v("minSnrGamma", c.minSnrGamma);
        v("minSnrPhi", c.minSnrPhi);
        v("conditionDropProbability", c.conditionDropProbability);
        v("guidanceScale", c.guidanceScale);
        v("guidanceInput", c.guidanceInput);
    } else {
        static_assert(std::is_same_v<std::remove_const_t<Config>, ControlNetConfig>);
        v("controlDim", c.controlDim);
        v("downsampleLayers", c.downsampleLayers);
        v("hiddenDim", c.hiddenDim);
        v("controlScale", c.controlScale);
    }
}

struct Writer {
    nlohmann::json& out;
    template <class T>
    void operator()(const char* name, const T& value) {
        out[name] = value;
    }
};

struct Reader {
    const nlohmann::json& in;
    const std::string& context;
    std::set<std::string> known;

    [[noreturn]] void fail(const std::string& name, const std::string& what) const {
        throw std::runtime_error(context + "." + name + ": " + what);
    }
    void operator()(const char* name, int64_t& value) {
        known.insert(name);
        const auto it = in.find(name);
        if (it == in.end()) return;
        if (it->is_number_integer()) {
            value = it->get<int64_t>();
        } else if (it->is_number_float()) {
            const double d = it->get<double>();
            if (!std::isfinite(d) || d != std::floor(d) || std::fabs(d) > 9.0e15)
                fail(name, "expected an integer, got " + it->dump());
            value = static_cast<int64_t>(d);
        } else {
            fail(name, std::string("expected an integer, got ") + it->type_name());
        }
    }
    void operator()(const char* name, double& value) {
        known.insert(name);
        const auto it = in.find(name);
        if (it == in.end()) return;
        if (!it->is_number()) fail(name, std::string("expected a number, got ") + it->type_name());
        value = it->get<double>();
        if (!std::isfinite(value)) fail(name, "expected a finite number");
    }
    void operator()(const char* name, bool& value) {
        known.insert(name);
        const auto it = in.find(name);
        if (it == in.end()) return;
        if (!it->is_boolean())
            fail(name, std::string("expected true or false, got ") + it->type_name());
        value = it->get<bool>();
    }
    void operator()(const char* name, std::string& value) {
        known.insert(name);
        const auto it = in.find(name);
        if (it == in.end()) return;
        if (!it->is_string()) fail(name, std::string("expected a string, got ") + it->type_name());
        value = it->get<std::string>();
        if (value.size() > 64) fail(name, "string longer than 64 characters");
    }
    void rejectUnknown() const {
        for (const auto& item : in.items())
            if (!known.count(item.key())) fail(item.key(), "unknown field");
    }
};

template <class Config>
Config readConfig(const nlohmann::json& json, const std::string& context) {
    if (!json.is_object())
        throw std::runtime_error(context + ": expected a JSON object, got " + json.type_name());
    Config config;
    Reader reader{json, context, {}};
    visitFields(config, reader);
    reader.rejectUnknown();
    return config;
}

void requireRange(const std::string& ctx, const char* name, int64_t v, int64_t lo, int64_t hi) {
    if (v < lo || v > hi)
        throw std::runtime_error(ctx + "." + name + ": " + std::to_string(v) + " is outside [" +
                                 std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

void requireRange(const std::string& ctx, const char* name, double v, double lo, double hi,
                  bool openHigh = false) {
    if (!std::isfinite(v) || v < lo || v > hi || (openHigh && v >= hi))
        throw std::runtime_error(ctx + "." + name + ": " + std::to_string(v) + " is outside [" +
                                 std::to_string(lo) + ", " + std::to_string(hi) +
                                 (openHigh ? ")" : "]"));
}

void requireOneOf(const std::string& ctx, const char* name, const std::string& v,
                  std::initializer_list<const char*> allowed) {
    std::string list;
    for (const char* a : allowed) {
        if (v == a) return;
        list += (list.empty() ? "" : ", ") + std::string(a);
    }
    throw std::runtime_error(ctx + "." + name + ": \"" + v + "\" is not one of " + list);
}

}  // namespace

void validate(const MoCmaeConfig& c) {
    const std::string ctx = "mocmae";
    requireRange(ctx, "inputDim", c.inputDim, 1, 4096);
    requireRange(ctx, "downsampleLayers", c.downsampleLayers, 0, 6);
    requireRange(ctx, "maxFrames", c.maxFrames, int64_t{1} << c.downsampleLayers, 100000);
    requireRange(ctx, "width", c.width, 1, 8192);
    requireRange(ctx, "latentDim", c.latentDim, 1, 4096);
    requireRange(ctx, "resBlocksPerStage", c.resBlocksPerStage, 0, 16);
    requireRange(ctx, "dilationGrowth", c.dilationGrowth, 1, 16);
    // The largest dilation must stay a sane convolution padding.
    int64_t dilation = 1;
    for (int64_t i = 1; i < c.resBlocksPerStage; ++i) {
        dilation *= c.dilationGrowth;
        if (dilation > 4096)
            throw std::runtime_error(ctx + ".dilationGrowth: dilation " + std::to_string(dilation) +
                                     " exceeds 4096");
    }
    requireRange(ctx, "encoderTransformerLayers", c.encoderTransformerLayers, 0, 64);
    requireRange(ctx, "decoderTransformerLayers", c.decoderTransformerLayers, 0, 64);
    requireRange(ctx, "heads", c.heads, 1, 64);
    if (c.width % c.heads != 0)
        throw std::runtime_error(ctx + ".heads: width " + std::to_string(c.width) +
                                 " is not divisible by " + std::to_string(c.heads) + " heads");
    requireRange(ctx, "ffMultiplier", c.ffMultiplier, 1, 16);
    requireRange(ctx, "dropout", c.dropout, 0.0, 1.0, true);
    requireRange(ctx, "maskRatio", c.maskRatio, 0.0, 1.0, true);
    requireRange(ctx, "maskedReconstructionWeight", c.maskedReconstructionWeight, 0.0, 1e6);
    requireRange(ctx, "contrastiveWeight", c.contrastiveWeight, 0.0, 1e6);
    requireRange(ctx, "temperature", c.temperature, 1e-4, 1e3);
    requireRange(ctx, "velocityWeight", c.velocityWeight, 0.0, 1e6);
    requireRange(ctx, "smoothL1Beta", c.smoothL1Beta, 1e-6, 1e3);
    requireRange(ctx, "klWeight", c.klWeight, 0.0, 1e6);
}

void validate(const CcditConfig& c) {
    const std::string ctx = "ccdit";
    requireRange(ctx, "latentDim", c.latentDim, 1, 4096);
    requireRange(ctx, "maxLatentTokens", c.maxLatentTokens, 1, 100000);
    requireRange(ctx, "width", c.width, 1, 8192);
    requireRange(ctx, "depth", c.depth, 1, 128);
    requireRange(ctx, "heads", c.heads, 1, 64);
    if (c.width % c.heads != 0)
        throw std::runtime_error(ctx + ".heads: width " + std::to_string(c.width) +
                                 " is not divisible by " + std::to_string(c.heads) + " heads");
    requireRange(ctx, "mlpMultiplier", c.mlpMultiplier, 1, 16);
    requireRange(ctx, "dropout", c.dropout, 0.0, 1.0, true);
    requireOneOf(ctx, "positionEmbedding", c.positionEmbedding, {"sinusoidal", "learned"});
    requireRange(ctx, "timestepFrequencyDim", c.timestepFrequencyDim, 2, 8192);
    if (c.timestepFrequencyDim % 2 != 0)
        throw std::runtime_error(ctx + ".timestepFrequencyDim: must be even");
    requireRange(ctx, "numTrainTimesteps", c.numTrainTimesteps, 1, 1000000);
    requireRange(ctx, "sentenceDim", c.sentenceDim, 1, 8192);
    requireRange(ctx, "wordDim", c.wordDim, 1, 8192);
    requireRange(ctx, "maxWords", c.maxWords, 1, 4096);
    requireOneOf(ctx, "blockType", c.blockType, {"ccdit", "dit"});
    requireOneOf(ctx, "target", c.target, {"v", "eps", "x0"});
    requireRange(ctx, "minSnrGamma", c.minSnrGamma, 1e-6, 1e9);
    requireRange(ctx, "minSnrPhi", c.minSnrPhi, 0.0, 1e9);
    if (c.useStableMinSnr && c.zeroTerminalSnr && c.minSnrPhi <= 0.0)
        throw std::runtime_error(ctx + ".minSnrPhi: must be > 0 with zeroTerminalSnr (SNR(T) = 0)");
    requireRange(ctx, "conditionDropProbability", c.conditionDropProbability, 0.0, 1.0);
    requireRange(ctx, "guidanceScale", c.guidanceScale, 0.0, 100.0);
}

void validate(const ControlNetConfig& c) {
    const std::string ctx = "controlnet";
    requireRange(ctx, "controlDim", c.controlDim, 2, 64);
    requireRange(ctx, "downsampleLayers", c.downsampleLayers, 0, 6);
    requireRange(ctx, "hiddenDim", c.hiddenDim, 1, 8192);
    requireRange(ctx, "controlScale", c.controlScale, 0.0, 100.0);
}

void validate(const ModelConfig& c) {
    validate(c.mocmae);
    validate(c.ccdit);
    validate(c.controlnet);
    if (c.ccdit.latentDim != c.mocmae.latentDim)
        throw std::runtime_error("model: ccdit.latentDim " + std::to_string(c.ccdit.latentDim) +
                                 " differs from mocmae.latentDim " +
                                 std::to_string(c.mocmae.latentDim));
    if (c.controlnet.downsampleLayers != c.mocmae.downsampleLayers)
        throw std::runtime_error(
            "model: controlnet.downsampleLayers " + std::to_string(c.controlnet.downsampleLayers) +
            " differs from mocmae.downsampleLayers " + std::to_string(c.mocmae.downsampleLayers));
    const int64_t factor = int64_t{1} << c.mocmae.downsampleLayers;
    const int64_t tokens = (c.mocmae.maxFrames + factor - 1) / factor;
    if (c.ccdit.maxLatentTokens < tokens)
        throw std::runtime_error("model: ccdit.maxLatentTokens " +
                                 std::to_string(c.ccdit.maxLatentTokens) + " is below the " +
                                 std::to_string(tokens) + " tokens of mocmae.maxFrames");
}

nlohmann::json toJson(const MoCmaeConfig& config) {
    nlohmann::json out = nlohmann::json::object();
    visitFields(config, Writer{out});
    return out;
}
nlohmann::json toJson(const CcditConfig& config) {
    nlohmann::json out = nlohmann::json::object();
    visitFields(config, Writer{out});
    return out;
}
nlohmann::json toJson(const ControlNetConfig& config) {
    nlohmann::json out = nlohmann::json::object();
    visitFields(config, Writer{out});
    return out;
}
nlohmann::json toJson(const ModelConfig& config) {
    return {{"mocmae", toJson(config.mocmae)},
            {"ccdit", toJson(config.ccdit)},
            {"controlnet", toJson(config.controlnet)}};
}

MoCmaeConfig moCmaeConfigFromJson(const nlohmann::json& json, const std::string& context) {
    MoCmaeConfig config = readConfig<MoCmaeConfig>(json, context);
    validate(config);
    return config;
}
CcditConfig ccditConfigFromJson(const nlohmann::json& json, const std::string& context) {
    CcditConfig config = readConfig<CcditConfig>(json, context);
    validate(config);
    return config;
}
ControlNetConfig controlNetConfigFromJson(const nlohmann::json& json, const std::string& context) {
    ControlNetConfig config = readConfig<ControlNetConfig>(json, context);
    validate(config);
    return config;
}

ModelConfig modelConfigFromJson(const nlohmann::json& json, const std::string& context) {
    if (!json.is_object())
        throw std::runtime_error(context + ": expected a JSON object, got " + json.type_name());
    ModelConfig config;
    for (const auto& item : json.items()) {
        const std::string sub = context + "." + item.key();
        if (item.key() == "mocmae")
            config.mocmae = moCmaeConfigFromJson(item.value(), sub);
        else if (item.key() == "ccdit")
            config.ccdit = ccditConfigFromJson(item.value(), sub);
        else if (item.key() == "controlnet")
            config.controlnet = controlNetConfigFromJson(item.value(), sub);
        else
            throw std::runtime_error(sub + ": unknown field");
    }
    validate(config);
    return config;
}

ModelConfig modelConfigByName(const std::string& name) {
    ModelConfig c;
    if (name == "paper") {
        // The struct defaults are the paper's values.
    } else if (name == "embedded") {
        // CPU scale: a few ms per ccDIT step on one core, trained on the project's own data.
        c.mocmae.width = 256;
        c.mocmae.latentDim = 16;
        c.mocmae.resBlocksPerStage = 2;
        c.mocmae.heads = 4;
        c.ccdit.latentDim = 16;
        c.ccdit.width = 256;
        c.ccdit.depth = 8;
        c.ccdit.heads = 4;
        c.controlnet.hiddenDim = 64;
    } else if (name == "tiny") {
        // Unit tests: every code path (skips, cross-attention, Transformer) at toy width.
        c.mocmae.maxFrames = 64;
        c.mocmae.width = 32;
        c.mocmae.latentDim = 8;
        c.mocmae.resBlocksPerStage = 2;
        c.mocmae.encoderTransformerLayers = 1;
        c.mocmae.heads = 2;
        c.mocmae.ffMultiplier = 2;
        c.ccdit.latentDim = 8;
        c.ccdit.maxLatentTokens = 16;
        c.ccdit.width = 32;
        c.ccdit.depth = 5;
        c.ccdit.heads = 2;
        c.ccdit.mlpMultiplier = 2;
        c.ccdit.timestepFrequencyDim = 32;
        c.ccdit.sentenceDim = 24;
        c.ccdit.wordDim = 20;
        c.ccdit.maxWords = 16;
        c.controlnet.hiddenDim = 16;
    } else {
        throw std::runtime_error("unknown model configuration \"" + name +
                                 "\" (known: paper, embedded, tiny)");
    }
    validate(c);
    return c;
}

ModelConfig loadModelConfig(const std::filesystem::path& path) {
    const std::string text = readFileLimited(path, size_t{1} << 20);
    nlohmann::json json;
    try {
        // Bounded depth: a config is two levels deep; deep nesting is hostile input.
        json = nlohmann::json::parse(
            text, [&](int depth, nlohmann::json::parse_event_t, nlohmann::json&) {
                if (depth > 8) throw std::runtime_error("nesting deeper than 8 levels");
                return true;
            });
    } catch (const std::runtime_error& e) {
        throw std::runtime_error(path.string() + ": invalid JSON: " + e.what());
    } catch (const nlohmann::json::exception& e) {
        throw std::runtime_error(path.string() + ": invalid JSON: " + e.what());
    }
    try {
        return modelConfigFromJson(json);
    } catch (const std::runtime_error& e) {
        throw std::runtime_error(path.string() + ": " + e.what());
    }
}

void saveModelConfig(const std::filesystem::path& path, const ModelConfig& config) {
    validate(config);
    writeFileAtomically(path, toJson(config).dump(2) + "\n");
}

}  // namespace come::model
