#pragma once
// Turns the Bandai Namco Research motion datasets (BVH + per-clip JSON labels) into a text-to-
// motion dataset in HumanML3D's layout (dataset_import.hpp, which does the shared work).
// Per source file: labels -> BVH -> FK -> rig map to the 22 SMPL joints (metres, Y up) ->
// resample to 20 fps (linear interpolation of positions), captions composed from the caption
// table for its content and style; then dataset_import's windows, features and mirrors.
// IDs: "b<dataset>_<content>_<style>_<take>" (+ "_w<k>" for windows of a long take), e.g.
// b2_walk-turn-left_normal_007; they never start with 'M'.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "come/skeleton/bvh.hpp"
#include "come/skeleton/dataset_import.hpp"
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

struct BandaiImportOptions : ImportOptions {
    std::filesystem::path input, rigMap, captions;
};
using BandaiImportReport = ImportReport;

// The whole import (importTakes with the rig map's BVH loader and the caption table's captions).
// Throws for unusable options, rig map, captions or output folder.
BandaiImportReport importBandai(const BandaiImportOptions& options);

}  // namespace come
