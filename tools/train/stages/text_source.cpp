#include "train/stages/text_source.hpp"

#include <fstream>
#include <stdexcept>

#include "come/skeleton/atomic_file.hpp"
#include "come/skeleton/json_fields.hpp"
#include "tensor/module_state.hpp"
#include "text/caching_text_encoder.hpp"
#include "text/default_text_encoder.hpp"
#include "text/hybrid_text_encoder.hpp"
#include "text/sentence_encoder.hpp"
#include "train/stages/text_stage.hpp"

namespace come::stages {

namespace fs = std::filesystem;

namespace {

// The model's name and PyPI package from the folder's SOURCE.txt (written by the fetch script:
// "NAME (licence...), as packaged in\nPyPI PACKAGE VERSION (..."); a folder without it is
// named after itself.
nlohmann::json sentenceSpecConfig(const fs::path& folder) {
    std::string name = fs::absolute(folder).lexically_normal().filename().string();
    std::string package = "unknown";
    const fs::path source = folder / "SOURCE.txt";
    if (fs::exists(source)) {
        const std::string text = readFileLimited(source, 64 * 1024);
        const auto space = text.find(' ');
        if (space != std::string::npos && space > 0) name = text.substr(0, space);
        const auto pypi = text.find("PyPI ");
        if (pypi != std::string::npos) {
            const auto begin = pypi + 5;
            const auto nameEnd = text.find(' ', begin);
            const auto versionEnd =
                nameEnd == std::string::npos ? nameEnd : text.find(' ', nameEnd + 1);
            if (versionEnd != std::string::npos)
                package = text.substr(begin, nameEnd - begin) +
                          "==" + text.substr(nameEnd + 1, versionEnd - nameEnd - 1);
        }
    }
    return {{"name", name}, {"package", package}, {"files", "sentence_encoder"}};
}

}  // namespace

bool isSentenceEncoderFolder(const fs::path& path) {
    return fs::is_regular_file(path / "modules.json") && fs::is_regular_file(path / "vocab.txt") &&
           fs::is_regular_file(path / "model.safetensors");
}

namespace {

TextSource loadSentenceSource(const fs::path& path) {
    TextSource out;
    out.path = path;
    out.spec.kind = "sentence";
    out.spec.config = sentenceSpecConfig(path);
    out.encoder = std::make_shared<text::CachingTextEncoder>(
        std::shared_ptr<const text::TextEncoder>(text::SentenceEncoder::load(path)));
    out.sentenceEncoderDir = path;
    return out;
}

// The embedded word-vocabulary encoder of a packaged model (kind "default" or "hybrid"):
// its configuration, vocabulary and weights, as a `come train text` run would give them.
TextSource loadModelWordSource(const fs::path& path) {
    LoadedModel model = loadModelDirectory(path);
    const TextEncoderSpec& spec = model.manifest.textEncoder;
    if (spec.kind != "default" && spec.kind != "hybrid")
        throw std::runtime_error(path.string() + ": the model's text encoder is '" + spec.kind +
                                 "', not the embedded word-vocabulary encoder");
    const auto* hybrid = dynamic_cast<const text::HybridTextEncoder*>(model.textEncoder.get());
    const auto* words = dynamic_cast<const text::DefaultTextEncoder*>(
        hybrid ? &hybrid->wordEncoder() : model.textEncoder.get());
    if (!words) throw std::logic_error(path.string() + ": word encoder expected");
    TextSource out;
    out.path = path;
    out.spec.kind = "default";
    out.spec.config = spec.kind == "hybrid" ? spec.config.at("words") : spec.config;
    out.vocabulary = words->vocabulary();
    out.weights = moduleState(*words->model());
    out.encoder = std::make_shared<text::CachingTextEncoder>(
        std::shared_ptr<const text::TextEncoder>(model.textEncoder, words));
    return out;
}

TextSource loadWordSource(const fs::path& path) {
    if (isModelDirectory(path)) return loadModelWordSource(path);
    if (!fs::exists(path / "config.json"))
        throw std::runtime_error(path.string() +
                                 ": neither a `come train text` run, a model directory, a "
                                 "sentence encoder folder (modules.json, vocab.txt, "
                                 "model.safetensors) nor a hybrid text file");
    FrozenTextEncoder run = loadTextRun(path);
    TextSource out;
    out.path = path;
    out.spec.kind = "default";
    out.spec.config = run.config.toJson();
    out.vocabulary = run.encoder->vocabulary();
    out.weights = std::move(run.weights);
    out.encoder = std::make_shared<text::CachingTextEncoder>(
        std::shared_ptr<const text::TextEncoder>(std::move(run.encoder)));
    return out;
}

// {"format": "come-hybrid-text", "version": 1, "words": PATH, "sentence": PATH}, paths
// relative to the file's folder.
TextSource loadHybridSource(const fs::path& file) {
    const std::string where = file.string();
    const nlohmann::json j = json_fields::parseStrict(readFileLimited(file, 64 * 1024), where, 4);
    if (!j.is_object()) json_fields::fail(where, "", "must be a JSON object");
    json_fields::checkKeys(j, {"format", "version", "words", "sentence"}, where, "");
    json_fields::checkFormat(j, "come-hybrid-text", 1, where);
    const auto resolve = [&](const char* key) {
        const fs::path p = json_fields::optionalString(j, key, where);
        if (p.empty()) json_fields::fail(where, key, "a path is required");
        return p.is_absolute() ? p : file.parent_path() / p;
    };
    const fs::path sentencePath = resolve("sentence");
    if (!isSentenceEncoderFolder(sentencePath))
        throw std::runtime_error(where + ": sentence: " + sentencePath.string() +
                                 " is not a sentence encoder folder");
    TextSource words = loadWordSource(resolve("words"));
    TextSource sentence = loadSentenceSource(sentencePath);
    TextSource out;
    out.path = file;
    out.spec.kind = "hybrid";
    out.spec.config = {{"words", words.spec.config}, {"sentence", sentence.spec.config}};
    out.vocabulary = std::move(words.vocabulary);
    out.weights = std::move(words.weights);
    out.sentenceEncoderDir = sentence.sentenceEncoderDir;
    // Each half caches its own encodings; the hybrid only packs them.
    out.encoder = std::make_shared<text::HybridTextEncoder>(words.encoder, sentence.encoder);
    return out;
}

}  // namespace

TextSource loadTextSource(const fs::path& path) {
    if (isSentenceEncoderFolder(path)) return loadSentenceSource(path);
    if (fs::is_regular_file(path)) return loadHybridSource(path);
    return loadWordSource(path);
}

}  // namespace come::stages
