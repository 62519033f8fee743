#pragma once
// A reader for any folder in HumanML3D's layout (HumanML3D itself, or what `come import-bvh`
// writes): SPLIT.txt ids, new_joint_vecs/ID.npy (T, 263), texts/ID.txt, Mean.npy/Std.npy, and
// labels.tsv (content/style, for evaluation) when present.
//
// Text lines are "caption#tok/POS tok/POS ...#start#end". start = end = 0 (or NaN, as HumanML3D
// reads it) means the whole clip; otherwise the line describes the sub-clip
// [floor(start * 20), floor(end * 20)) and becomes its own item "ID#LINE" with that caption
// alone, as HumanML3D's Text2MotionDataset does. Items shorter than minFrames are dropped (as
// HumanML3D drops them); a clip whose lines are all sub-clips has no whole-clip item.
// Differences from HumanML3D, on purpose: a malformed line is an error naming file and line
// (HumanML3D's try/except silently drops the whole clip); clips longer than 200 frames are kept
// and cropped at load time (HumanML3D drops them; set dropLonger to do the same). Ids whose
// motion file is missing are skipped with a warning, as HumanML3D skips them.
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "come/skeleton/humanml3d.hpp"
#include "come/skeleton/normalization.hpp"

namespace come {

struct DatasetText {
    std::string caption;
    std::vector<std::string> tokens;  // "word/POS"
    float start = 0.0f, end = 0.0f;   // seconds; 0, 0 = whole clip
};

struct DatasetItem {
    std::string name;       // ID, or ID#LINE for a sub-clip
    std::string id;         // the file id (with its M prefix, if any)
    bool mirrored = false;  // id starts with 'M' (HumanML3D's mirrored copies)
    int startFrame = 0;     // range of the motion file this item uses
    int endFrame = 0;
    std::vector<DatasetText> texts;
    FeatureClip features;        // frames [startFrame, endFrame) (empty when loadFeatures is off)
    std::string content, style;  // from labels.tsv when present (M ids take their source's)
    int frames() const { return endFrame - startFrame; }
};

struct DatasetOptions {
    int minFrames = kMinFrames;  // HumanML3D's min_motion_len (40 at 20 fps)
    bool dropLonger = false;     // HumanML3D drops motions of 200 frames or more
    bool loadFeatures = true;
    size_t maxIds = 2'000'000;            // bounds the split file
    int64_t maxTotalFrames = 50'000'000;  // bounds memory (~52 GB of features)
};

struct MotionDataset {
    std::filesystem::path dir;
    std::string split;
    std::vector<DatasetItem> items;
    std::optional<NormalizationStats> stats;  // Mean.npy / Std.npy when both exist
    std::vector<std::string> warnings;        // skipped ids and short sub-clips
    int64_t totalFrames() const;
};

// Reads DIR/SPLIT.txt and every clip it lists. Errors name the file and line.
MotionDataset loadMotionDataset(const std::filesystem::path& dir, const std::string& split,
                                const DatasetOptions& options = {});

// A dataset folder's name for shipped files (model.json, cards, evaluator.json): its last path
// component ("out/dataset/" -> "dataset"), never the machine's absolute path.
std::string datasetName(const std::filesystem::path& dir);

// One texts/ID.txt file's lines; errors name `nameForErrors` and the line.
std::vector<DatasetText> parseTexts(const std::string& text, const std::string& nameForErrors);
// Ids of a split file: one per line, [A-Za-z0-9_.-]{1,128}, blank lines ignored, duplicates
// are errors.
std::vector<std::string> parseSplitIds(const std::string& text, const std::string& nameForErrors,
                                       size_t maxIds = 2'000'000);
// labels.tsv: id -> {content, style}; needs columns "id", "content", "style".
std::map<std::string, std::pair<std::string, std::string>> parseLabels(
    const std::string& text, const std::string& nameForErrors);

// HumanML3D's training crop: length = min(frames, maxFrames) rounded down to a multiple of 4,
// one unit (4) shorter with probability 1/3 ("double" coin), never below minFrames (nor above
// frames); start uniform in [0, frames - length]. Deterministic for a given generator state.
struct FrameWindow {
    int start = 0, length = 0;
};
FrameWindow trainingWindow(int frames, std::mt19937_64& rng, int maxFrames = kMaxFrames,
                           int minFrames = kMinFrames);
// Evaluation's deterministic choice: the same length rule without the coin, centred window.
FrameWindow evaluationWindow(int frames, int maxFrames = kMaxFrames, int minFrames = kMinFrames);
// Uniform integer in [0, bound), identical on every standard library.
uint64_t uniformBelow(std::mt19937_64& rng, uint64_t bound);

}  // namespace come
