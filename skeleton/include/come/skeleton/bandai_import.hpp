#pragma once
// Turns the Bandai Namco Research motion datasets (BVH + per-clip JSON labels) into a text-to-
// motion dataset in HumanML3D's layout:
//   new_joints/ID.npy (T, 22, 3)     joints recovered from the features (as HumanML3D publishes)
//   new_joint_vecs/ID.npy (T, 263)   HumanML3D features (featuresFromJoints)
//   texts/ID.txt                     "caption#lemma/POS ...#0.0#0.0" lines
//   train.txt val.txt test.txt       ids, one per line (train lists the mirrored M ids too)
//   all.txt                          every id
//   Mean.npy Std.npy                 over the training split incl. mirrored copies
//   labels.tsv                       id, dataset, content, style, take, split, source, frames
// Pipeline per source file: labels -> BVH -> FK -> rig map to the 22 SMPL joints (metres, Y up)
// -> resample to 20 fps (linear interpolation of positions) -> skip if < 40 frames -> long takes
// cut into windows -> features. Training clips also get a mirrored copy M<ID> (mirrorJoints
// before processing, captions through mirrorCaption), as HumanML3D does.
// IDs: "b<dataset>_<content>_<style>_<take>" (+ "_w<k>" for windows of a long take), e.g.
// b2_walk-turn-left_normal_007; they never start with 'M'.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "come/skeleton/bvh.hpp"
#include "come/skeleton/humanml3d.hpp"
#include "come/skeleton/rig_map.hpp"

namespace come {

// One source take, found on disk.
struct BandaiSource {
    std::filesystem::path bvh, labels;  // data/NAME.bvh, data/NAME.json
    std::string dataset;                // "dataset-1"
    std::string content, style;         // label names without the dataset prefix
    int take = 0;                       // the file's trailing number
    std::string id;                     // b1_walk_normal_001
};

// Finds every data/*.bvh under `input`: `input` is an extracted dataset folder (holding cfg/ and
// data/) or a folder up to two levels above such folders (the archives unpack to
// dataset/Bandai-Namco-Research-Motiondataset-N/). Labels come from each clip's JSON ({"content":
// i, "style": j}, indices into cfg/content_label.txt and cfg/style_label.txt) and must agree with
// the file name. Sorted by id. Problems with single clips (missing or bad JSON, label/name
// mismatch) are appended to `problems` and the clip is left out; a folder without labels
// throws.
std::vector<BandaiSource> findBandaiSources(const std::filesystem::path& input,
                                            std::vector<std::string>& problems);

// FK of every frame, mapped by the rig to the 22 joints (metres, Y up), at the BVH's own rate.
JointClip jointsFromBvh(const BvhClip& clip, const BoundRigMap& rig);

// Linear interpolation of positions from `fromFps` to `toFps`; output frame k is at time
// k / toFps, for every k with k / toFps <= (frames - 1) / fromFps.
JointClip resampleJoints(const JointClip& clip, double fromFps, double toFps);

// [start, end) frame windows of a take: the whole take when frames <= longTakeFrames, else
// ceil(frames / windowFrames) equal consecutive windows.
std::vector<std::pair<int, int>> takeWindows(int frames, int longTakeFrames, int windowFrames);

struct BandaiImportOptions {
    std::filesystem::path input, rigMap, captions, output;
    int jobs = 0;          // 0 = hardware threads
    uint64_t seed = 1234;  // split
    double valFraction = 0.05, testFraction = 0.15;
    int minFrames = kMinFrames;           // at 20 fps, after resampling
    int longTakeFrames = 2 * kMaxFrames;  // longer takes are cut into windows ...
    int windowFrames = kMaxFrames;        // ... of about this many frames
    bool mirror = true;
    bool overwrite = false;  // allow an output folder that holds a previous import
    bool progress = true;
};

struct BandaiImportReport {
    int sources = 0;  // files found
    int clips = 0;    // clips written (windows count separately; mirrors not)
    int mirrored = 0;
    int skippedShort = 0;
    int failed = 0;                    // bad files (reported, skipped)
    int train = 0, val = 0, test = 0;  // clip counts (without mirrors)
    int64_t frames = 0;                // feature frames written (without mirrors)
    double seconds = 0.0;
    std::vector<std::string> problems;  // one line per skipped or failed file
};

// The whole import. Every output file is written atomically; a bad source file writes nothing;
// the split files, Mean/Std and labels.tsv are written last, so a dataset folder is complete
// once train.txt exists. Throws for unusable options, rig map, captions or output folder.
BandaiImportReport importBandai(const BandaiImportOptions& options);

}  // namespace come
