#pragma once
// The model directory: everything generation needs, in one folder a studio can ship.
//
//   model.json              manifest: format version, MoCMAE / ccDIT / ControlNet configurations,
//                           text encoder kind and configuration, diffusion schedule, latent
//                           statistics, example prompts
//   mocmae.safetensors      MoCMAE weights (EMA)          ccdit.safetensors   ccDIT weights (EMA)
//   text_encoder.safetensors + vocabulary.json            the embedded default text encoder,
//   sentence_encoder/                                     a pretrained sentence encoder's own
//                                                         files (all-MiniLM-L6-v2), both side
//                                                         by side (kind "hybrid"), or
//   clip_text.safetensors + the CLIP merges file          a user-supplied CLIP text tower
//   controlnet.safetensors  optional COME-ControlNet
//   lcm.safetensors         optional consistency-distilled student of the ccDIT (sampler "lcm")
//   Mean.npy, Std.npy       the dataset's feature statistics (normalisation inside the model)
//   training_captions.json + .safetensors   optional: the distinct training captions and their
//                           sentence vectors (runtime/caption_index)
//   MODEL_CARD.md           data, licence, training, evaluation
//
// Loading checks every tensor against the configuration and names the first mismatch.
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "come/skeleton/normalization.hpp"
#include "diffusion/noise_schedule.hpp"
#include "model/ccdit.hpp"
#include "model/config.hpp"
#include "model/controlnet.hpp"
#include "model/mocmae.hpp"
#include "runtime/caption_index.hpp"
#include "runtime/compute_device.hpp"
#include "tensor/safetensors_torch.hpp"
#include "text/text_encoder.hpp"
#include "text/word_vocabulary.hpp"

namespace come {

inline constexpr int kModelFormatVersion = 1;

// ccDIT works on standardised latents: (z - mean) / std per channel, measured on the training set.
struct LatentStats {
    std::vector<float> mean, std;
};

struct TextEncoderSpec {
    std::string kind = "default";  // "default" | "sentence" | "hybrid" | "clip"
    // DefaultTextConfig, ClipTextConfig, or for "sentence" {"name", "package", "files"}: the
    // model's name, the PyPI package its weights come from, and the folder (inside the model
    // directory) that holds them; for "hybrid" (text/hybrid_text_encoder) {"words":
    // DefaultTextConfig, "sentence": {"name", "package", "files"}}, with both kinds' files.
    nlohmann::json config = nlohmann::json::object();
    std::string clipMerges;  // kind "clip": path of bpe_simple_vocab_16e6.txt.gz (relative
                             // to the model directory, or absolute)
};

// A consistency-distilled student shipped beside the ccDIT (diffusion/lcm): the ccDIT's
// configuration with the guidance scale as an input (guidanceInput), its weights in
// lcm.safetensors. JSON: "student": {"kind": "lcm", "consistency_interval", "guidance_range":
// [min, max], "default_steps"}.
struct StudentSpec {
    int64_t consistencyInterval = 100;            // the grid it was distilled on
    double guidanceMin = 1.0, guidanceMax = 5.0;  // the guidance scales it was distilled on
    int defaultSteps = 2;
    // The steps it can take: the grid's points.
    int gridPoints(int64_t numTrainTimesteps) const {
        return static_cast<int>(numTrainTimesteps / consistencyInterval);
    }
};
inline constexpr const char* kStudentWeights = "lcm.safetensors";

struct ModelManifest {
    std::string name = "come";
    std::string description;
    model::ModelConfig config;
    bool hasControlNet = false;
    std::optional<StudentSpec> student;
    TextEncoderSpec textEncoder;
    diffusion::NoiseScheduleConfig schedule;
    LatentStats latentStats;
    std::vector<std::string> examplePrompts;
};

nlohmann::json manifestToJson(const ModelManifest& manifest);
ModelManifest manifestFromJson(const nlohmann::json& json, const std::string& source);
// The folder a "sentence" text encoder's configuration names, checked to stay inside the model
// directory; errors name `where`.
std::string sentenceEncoderFolder(const nlohmann::json& config, const std::string& where);

// A model ready to run: modules in eval mode, weights loaded.
struct LoadedModel {
    std::filesystem::path dir;
    ModelManifest manifest;
    model::MoCmae mocmae{nullptr};
    model::Ccdit ccdit{nullptr};
    model::ControlNet controlnet{nullptr};  // null without a ControlNet
    model::Ccdit student{nullptr};          // null without a distilled student
    std::shared_ptr<const text::TextEncoder> textEncoder;
    std::shared_ptr<const CaptionIndex> captionIndex;  // null without training_captions.json
    NormalizationStats featureStats;
    // Where the networks run: the ccDIT and the ControlNet on `device` in `dtype`, the MoCMAE on
    // `device` in float32. The text encoder stays on the CPU: it runs once per request, and its
    // outputs are moved once, not per step.
    ComputePlacement placement;
};

// `progress` (optional) hears each part loaded (manifest, MoCMAE, ccDIT, ControlNet, student, text
// encoder, statistics); returning false aborts the load with come::Cancelled.
// Whether `dir` holds a model.json (a model directory rather than a training run).
bool isModelDirectory(const std::filesystem::path& dir);

LoadedModel loadModelDirectory(const std::filesystem::path& dir,
                               const std::function<bool(int done, int total)>& progress = {},
                               const ComputePlacement& placement = {});
// Moves a loaded model's networks to `placement` (see LoadedModel::placement).
void placeModel(LoadedModel& model, const ComputePlacement& placement);

// What a training run hands over to be packaged.
struct ModelDirectoryContents {
    ModelManifest manifest;
    NamedTensors mocmae, ccdit, controlnet, textEncoder;
    NamedTensors student;                              // with manifest.student
    std::optional<text::WordVocabulary> vocabulary;    // kinds "default" and "hybrid"
    std::filesystem::path sentenceEncoderDir;          // "sentence", "hybrid": copied in
    std::shared_ptr<const CaptionIndex> captionIndex;  // written as training_captions.json
    NormalizationStats featureStats;
    std::string modelCard;
    bool storeHalf = false;  // float16 storage (the loader widens to float32)
};

// Writes into a temporary sibling folder, then renames it over `dir` (replacing a previous model).
void writeModelDirectory(const std::filesystem::path& dir, const ModelDirectoryContents& contents);

}  // namespace come
