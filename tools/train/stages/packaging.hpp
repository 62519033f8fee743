#pragma once
// Packaging finished stage runs into a model directory (runtime/model_directory.hpp) that
// come::Generator::load reads: the EMA weights of each stage, the configurations, the text
// encoder's vocabulary, the dataset's Mean/Std, the latent statistics the ccDIT run measured,
// example prompts (the dataset's most frequent training captions) and a model card skeleton
// with the training steps and times of each stage.
#include <filesystem>
#include <optional>

#include "runtime/model_directory.hpp"
#include "train/stages/motion_batches.hpp"

namespace come::stages {

struct PackageInputs {
    std::filesystem::path mocmaeRun, textRun, ccditRun;
    std::optional<std::filesystem::path> controlnetRun;
    std::filesystem::path data;  // the dataset the runs trained on (captions, licence notes)
    bool storeHalf = false;
};

ModelDirectoryContents packageContents(const PackageInputs& inputs);
// The distinct training captions of `data` (most frequent first), embedded by the model's text
// encoder, with the familiar_similarity of its kind.
std::shared_ptr<const CaptionIndex> trainingCaptionIndex(const MotionClips& data,
                                                         const text::TextEncoder& encoder,
                                                         const std::string& textEncoderKind);
void packageModel(const PackageInputs& inputs, const std::filesystem::path& outDir);

}  // namespace come::stages
