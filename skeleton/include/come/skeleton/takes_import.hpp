#pragma once
// A studio's own motion capture as a text-to-motion dataset: a folder of takes (BVH, or the
// first animation of FBX / glTF / GLB / COLLADA files, searched recursively), each read through
// its own skeleton (mapped as characters are: readMotionFileJoints), and a captions table:
//   CSV   a header naming the columns: file, caption (required), start, end (seconds; a caption
//         of part of its take), content, style (labels that stratify the split), split
//         (train, val or test: pins the take, e.g. a studio's fixed test set; the other takes
//         are split as usual); one caption a row, as many rows per take as it has captions
//   JSON  {"takes": [{"file": "walk_01.bvh", "captions": ["A person walks.", {"text": "...",
//         "start": 1.0, "end": 4.5}], "content": "walk", "style": "tired", "split": "test"}]}
// "file" is a path relative to the folder or a glob ("walks/*.bvh"; without '/', it matches file
// names in any subfolder). Then dataset_import: splits by take, windows, features, mirrored
// copies with left and right swapped in the captions. Bad takes and bad rows are one line each
// in the report (file and line named); the rest is imported.
#include <filesystem>
#include <string>
#include <vector>

#include "come/skeleton/dataset_import.hpp"

namespace come {

struct TakeCaptionRow {
    std::string file;  // path or glob
    std::string text;
    double start = 0.0, end = 0.0;  // 0, 0: the whole take
    std::string content, style;
    std::string split;  // "", "train", "val" or "test"
    std::string where;  // "captions.csv:12", for reports
};

// Rows of a CSV or JSON captions table (by extension). Rows that cannot be used (an empty
// caption, bad times) are left out with a line in `problems`; a table that cannot be read at all
// (no header, malformed JSON, unknown fields) throws naming the file and line or field.
std::vector<TakeCaptionRow> readTakeCaptions(const std::filesystem::path& path,
                                             std::vector<std::string>& problems);
// The same from text: JSON when `json`, else CSV; `name` names it in errors.
std::vector<TakeCaptionRow> parseTakeCaptions(std::string_view text, const std::string& name,
                                              bool json, std::vector<std::string>& problems);

struct TakesImportOptions : ImportOptions {
    std::filesystem::path input, captions;
    std::filesystem::path jointMap;  // optional: one JSON joint map for every take's rig
    std::filesystem::path lexicon;   // optional caption table whose lexicon tags the words
    std::string upAxis;              // optional: every take's up axis ("+Z", ...), else detected
};

ImportReport importTakeFolder(const TakesImportOptions& options);

}  // namespace come
