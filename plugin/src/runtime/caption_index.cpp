#include "runtime/caption_index.hpp"

#include <algorithm>
#include <stdexcept>

#include "come/skeleton/atomic_file.hpp"
#include "come/skeleton/json_fields.hpp"
#include "tensor/safetensors_torch.hpp"

namespace come {

namespace fs = std::filesystem;

namespace {

constexpr size_t kMaxCaptions = 200'000;
constexpr size_t kMaxFileBytes = size_t{64} << 20;
constexpr size_t kEmbedBatch = 64;
const char* const kListFile = "training_captions.json";
const char* const kEmbeddingsFile = "training_captions.safetensors";

torch::Tensor unitRows(const torch::Tensor& x) {
    return x / x.norm(2, {1}, true).clamp_min(1e-12);
}

void checkThreshold(float t, const std::string& where) {
    if (!(t >= -1.0f && t <= 1.0f))
        throw std::runtime_error(where + ": familiar_similarity must be in [-1, 1]");
}

}  // namespace

CaptionIndex::CaptionIndex(std::vector<std::string> captions, float familiarSimilarity,
                           torch::Tensor embeddings)
    : captions_(std::move(captions)),
      familiarSimilarity_(familiarSimilarity),
      embeddings_(std::move(embeddings)) {}

std::shared_ptr<const CaptionIndex> CaptionIndex::build(const text::TextEncoder& encoder,
                                                        std::vector<std::string> captions,
                                                        float familiarSimilarity) {
    checkThreshold(familiarSimilarity, "caption index");
    if (captions.empty() || captions.size() > kMaxCaptions)
        throw std::invalid_argument("caption index: 1.." + std::to_string(kMaxCaptions) +
                                    " captions needed, got " + std::to_string(captions.size()));
    c10::InferenceMode inference;
    std::vector<torch::Tensor> rows;
    for (size_t begin = 0; begin < captions.size(); begin += kEmbedBatch) {
        const size_t end = std::min(captions.size(), begin + kEmbedBatch);
        const std::vector<std::string> batch(captions.begin() + long(begin),
                                             captions.begin() + long(end));
        rows.push_back(
            encoder.familiarityEncoder().encode(batch).sentence.to(torch::kCPU, torch::kFloat));
    }
    // Stored as float16: round now, so a built index answers as a loaded one does.
    auto embeddings = unitRows(torch::cat(rows)).to(torch::kHalf).to(torch::kFloat);
    return std::shared_ptr<const CaptionIndex>(
        new CaptionIndex(std::move(captions), familiarSimilarity, std::move(embeddings)));
}

std::shared_ptr<const CaptionIndex> CaptionIndex::load(const fs::path& modelDir,
                                                       int64_t sentenceDim) {
    const fs::path file = modelDir / kListFile;
    if (!fs::exists(file)) return nullptr;
    const std::string name = file.string();
    const auto j = json_fields::parseStrict(readFileLimited(file, kMaxFileBytes), name, 4);
    if (!j.is_object()) json_fields::fail(name, "", "must be a JSON object");
    json_fields::checkKeys(j, {"format", "version", "familiar_similarity", "captions"}, name, "");
    if (!j.contains("format") || !j["format"].is_string() ||
        j["format"] != "come-training-captions")
        json_fields::fail(name, "format", "must be \"come-training-captions\"");
    if (!j.contains("version") || !j["version"].is_number_integer() || j["version"] != 1)
        json_fields::fail(name, "version", "must be 1");
    if (!j.contains("familiar_similarity") || !j["familiar_similarity"].is_number())
        json_fields::fail(name, "familiar_similarity", "must be a number");
    const double threshold = j["familiar_similarity"].get<double>();
    if (!(threshold >= -1.0 && threshold <= 1.0))
        json_fields::fail(name, "familiar_similarity", "must be in [-1, 1]");
    if (!j.contains("captions") || !j["captions"].is_array() || j["captions"].empty())
        json_fields::fail(name, "captions", "must be a non-empty array of strings");
    if (j["captions"].size() > kMaxCaptions)
        json_fields::fail(name, "captions", "more than " + std::to_string(kMaxCaptions));
    std::vector<std::string> captions;
    for (size_t i = 0; i < j["captions"].size(); ++i) {
        const auto& c = j["captions"][i];
        if (!c.is_string() || c.get<std::string>().empty())
            json_fields::fail(name, "captions[" + std::to_string(i) + "]",
                              "must be a non-empty string");
        captions.push_back(c.get<std::string>());
    }

    const fs::path tensorsFile = modelDir / kEmbeddingsFile;
    if (!fs::exists(tensorsFile))
        throw std::runtime_error(tensorsFile.string() + ": missing (" + name + " needs it)");
    const auto tensors = loadTensors(tensorsFile, /*widenToFloat32=*/true);
    const auto it = tensors.find("embeddings");
    if (it == tensors.end() || tensors.size() != 1)
        throw std::runtime_error(tensorsFile.string() + ": must hold one tensor, \"embeddings\"");
    const torch::Tensor& e = it->second;
    if (e.dim() != 2 || e.size(0) != static_cast<int64_t>(captions.size()) ||
        e.size(1) != sentenceDim)
        throw std::runtime_error(tensorsFile.string() + ": embeddings must be (" +
                                 std::to_string(captions.size()) + ", " +
                                 std::to_string(sentenceDim) + "), one row per caption of " + name);
    if (!torch::isfinite(e).all().item<bool>())
        throw std::runtime_error(tensorsFile.string() + ": embeddings are not finite");
    return std::shared_ptr<const CaptionIndex>(
        new CaptionIndex(std::move(captions), static_cast<float>(threshold), unitRows(e)));
}

void CaptionIndex::save(const fs::path& modelDir) const {
    const nlohmann::json j = {{"format", "come-training-captions"},
                              {"version", 1},
                              {"familiar_similarity", familiarSimilarity_},
                              {"captions", captions_}};
    saveTensors(modelDir / kEmbeddingsFile, {{"embeddings", embeddings_}}, {}, /*storeHalf=*/true);
    writeFileAtomically(modelDir / kListFile, j.dump(1) + "\n");
}

PromptFamiliarity CaptionIndex::familiarity(const text::TextEncoder& encoder,
                                            const std::string& prompt, size_t count) const {
    PromptFamiliarity out;
    if (count == 0) return out;
    c10::InferenceMode inference;
    const auto query = unitRows(
        encoder.familiarityEncoder().encode({prompt}).sentence.to(torch::kCPU, torch::kFloat));
    if (query.size(1) != embeddings_.size(1))
        throw std::runtime_error("caption index: the text encoder is not the model's own");
    const auto similarity = embeddings_.matmul(query[0]);
    const int64_t k = std::min<int64_t>(int64_t(count), similarity.size(0));
    const auto top = similarity.topk(k);
    const auto values = std::get<0>(top), indices = std::get<1>(top);
    for (int64_t i = 0; i < k; ++i)
        out.nearest.push_back(
            {captions_[size_t(indices[i].item<int64_t>())], values[i].item<float>()});
    out.familiar = out.nearest.front().similarity >= familiarSimilarity_;
    return out;
}

float defaultFamiliarSimilarity(const std::string& textEncoderKind) {
    // Measured against the 1,702 Bandai training captions. all-MiniLM-L6-v2: everyday
    // paraphrases of trained contents score 0.56 to 0.96, prompts of other activities
    // (swimming, juggling, sitting down, a cartwheel) 0.32 to 0.50, unrelated text 0.17 to 0.29.
    // The hybrid encoder judges familiarity in the same sentence encoder's space.
    if (textEncoderKind == "sentence" || textEncoderKind == "hybrid") return 0.55f;
    // The embedded encoder's sentence space is compressed (trained on 1,702 captions only):
    // paraphrases 0.78 to 0.95, unrelated text 0.62 to 0.74. CLIP is not calibrated here (no
    // weights can be had); its text embeddings share that compression.
    return 0.75f;
}

}  // namespace come
