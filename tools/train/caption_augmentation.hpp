#pragma once
// Caption augmentation for a ccDIT on a hybrid text encoder: training captions rewritten with
// words no training caption uses ("walks" -> "treads") or whole phrases reworded ("walks
// backwards" -> "backpedals"), so the word-vocabulary half drops them and the sentence encoder
// has to carry their meaning, as it must for a user's own wording. Keys are words or phrases
// (words joined by single spaces); at each word the longest key that matches is swapped.
// Sides, body parts and numbers are never swapped (the table has none). Each caption has a few
// fixed variants (so the frozen encoders' caches stay bounded); a training draw keeps the
// caption with probability 1 - `probability`, else takes one of its variants. Every choice is
// a hash of (seed, caption, step, position): resumed runs draw the same captions.
// Configuration (a ccDIT stage file's "caption_augmentation" field):
//   {"probability": 0.5, "variants": 4, "swap_probability": 0.7,
//    "synonyms": SOURCE | [SOURCE, ...]}, SOURCE = FILE | {"word or phrase": ["replacement", ...]}
// FILE (relative to the stage file's folder): {"format": "come-synonyms", "version": 1,
// "synonyms": {...}}, the format of assets/eval/synonyms.json. Several sources are merged (a
// key in two gets both lists). The run records the merged table itself, not the files.
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace come::train {

struct CaptionAugmentationConfig {
    double probability = 0.0;  // 0: off
    int variants = 4;
    double swapProbability = 0.7;  // per word with synonyms, in a variant
    std::map<std::string, std::vector<std::string>>
        synonyms;  // lowercase word or phrase -> replacements

    bool enabled() const { return probability > 0.0 && !synonyms.empty(); }
    nlohmann::json toJson() const;
    // Strict: unknown keys, wrong types, out-of-range values and unreadable files are errors
    // naming `source`; a relative FILE is read from `baseDir`.
    static CaptionAugmentationConfig fromJson(const nlohmann::json& json, const std::string& source,
                                              const std::filesystem::path& baseDir);
};

class CaptionAugmenter {
  public:
    CaptionAugmenter(CaptionAugmentationConfig config, uint64_t seed);

    // Variant `k` (0-based, < variants) of `caption`: each word or phrase that has synonyms
    // swapped with swapProbability (at least one when any has), the first letter's case kept.
    std::string variant(const std::string& caption, int k) const;
    // The caption a training draw uses for the clip at `position` of step `step`.
    std::string pick(const std::string& caption, int64_t step, int64_t position) const;

  private:
    CaptionAugmentationConfig config_;
    uint64_t seed_;
};

}  // namespace come::train
