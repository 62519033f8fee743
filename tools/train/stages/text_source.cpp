#include "train/stages/text_source.hpp"

#include <fstream>
#include <stdexcept>

#include "come/skeleton/atomic_file.hpp"
#include "text/caching_text_encoder.hpp"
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

TextSource loadTextSource(const fs::path& path) {
    TextSource out;
    out.path = path;
    if (isSentenceEncoderFolder(path)) {
        out.spec.kind = "sentence";
        out.spec.config = sentenceSpecConfig(path);
        out.encoder = std::make_shared<text::CachingTextEncoder>(
            std::shared_ptr<const text::TextEncoder>(text::SentenceEncoder::load(path)));
        out.sentenceEncoderDir = path;
        return out;
    }
    if (!fs::exists(path / "config.json"))
        throw std::runtime_error(path.string() +
                                 ": neither a `come train text` run nor a sentence encoder "
                                 "folder (modules.json, vocab.txt, model.safetensors)");
    FrozenTextEncoder run = loadTextRun(path);
    out.spec.kind = "default";
    out.spec.config = run.config.toJson();
    out.vocabulary = run.encoder->vocabulary();
    out.weights = std::move(run.weights);
    out.encoder = std::make_shared<text::CachingTextEncoder>(
        std::shared_ptr<const text::TextEncoder>(std::move(run.encoder)));
    return out;
}

}  // namespace come::stages
