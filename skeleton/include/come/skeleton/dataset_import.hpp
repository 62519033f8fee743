#pragma once
// The import pipeline every source layout shares (the Bandai Namco datasets, a studio's own
// folder of takes): takes loaded as 20 fps joints, split by take, cut into windows when long,
// processed as HumanML3D does, mirrored for training, written in HumanML3D's layout:
//   new_joints/ID.npy (T, 22, 3)     joints recovered from the features (as HumanML3D publishes)
//   new_joint_vecs/ID.npy (T, 263)   HumanML3D features (featuresFromJoints)
//   texts/ID.txt                     "caption#lemma/POS ...#start#end" lines
//   train.txt val.txt test.txt       ids, one per line (train lists the mirrored M ids too)
//   all.txt                          every id
//   Mean.npy Std.npy                 over the training split incl. mirrored copies
//   labels.tsv                       id, dataset, content, style, take, split, source, frames
//   import_report.txt                the counts and one line per skipped or failed file
// Every file is written atomically; a take that fails writes nothing; the lists, statistics and
// labels come last and train.txt at the very end, so a folder is complete once train.txt exists.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "come/skeleton/dataset_split.hpp"
#include "come/skeleton/humanml3d.hpp"

namespace come {

// One take to import.
struct ImportTake {
    std::string id;          // unique; never starts with 'M' (the mirrors' prefix)
    std::string source;      // the file, for reports
    std::string sourceName;  // labels.tsv's source column
    std::string dataset, content, style;
    int take = 0;
    std::string stratum, poolStratum;    // split strata (dataset_split.hpp)
    std::optional<Split> split;          // pinned by the source; else drawn with the strata
    std::vector<std::string> textLines;  // "sentence#tags#start#end"; a take with timed lines
                                         // (start or end not 0) is kept whole, never windowed
};

struct ImportOptions {
    std::filesystem::path output;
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

struct ImportReport {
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

// The take's motion as joints at 20 fps (metres, Y up, HumanML3D order); throws naming the file.
using TakeLoader = std::function<JointClip(const ImportTake&)>;

// Imports `takes` into options.output. `problems` (files found but left out before loading) go
// into the report, counted among the sources and the failures; `notes` (say, caption rows left
// out) are reported first and not counted. Throws for unusable options or output folder, or
// when no training clip results.
ImportReport importTakes(const std::vector<ImportTake>& takes, const TakeLoader& load,
                         const ImportOptions& options, std::vector<std::string> problems = {},
                         const std::vector<std::string>& notes = {});

// [start, end) frame windows of a take: the whole take when frames <= longTakeFrames, else
// ceil(frames / windowFrames) equal consecutive windows.
std::vector<std::pair<int, int>> takeWindows(int frames, int longTakeFrames, int windowFrames);

}  // namespace come
