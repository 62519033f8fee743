#pragma once
// Real Bandai Namco BVH takes for the tests, extracted once from the shared archives into the
// build tree (the stamp makes later runs free; the rename makes parallel runs safe).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "come/skeleton/humanml3d.hpp"

namespace come::test {

// The clips every BVH test uses (dataset 1: walk, bow, kick).
const std::vector<std::string>& bandaiClipNames();

// Extracts the clips from `archive` (once) and returns the folder holding `<name>.bvh`; throws
// std::runtime_error when tar fails.
std::filesystem::path extractBandaiClips(const std::filesystem::path& archive);

// Takes of other contents than the HumanML3D reference clip 012314 (a walk, on which the
// mannequin's rest pose was measured), so that the retargeting, foot-lock and root-path tests
// check motion they were not calibrated on: a run, a turn while walking, a kick.
struct BandaiMotion {
    std::string name;  // the take, e.g. "dataset-1_run_happy_001"
    FeatureClip features;
};

// The takes as HumanML3D features, through the importer's own path (assets/rigs/bandai.json, FK,
// 30 -> 20 fps, featuresFromJoints), at most `maxFrames` rows each; extracted from the archives
// under `shared` once per build tree. Throws std::runtime_error when an archive or take is missing.
std::vector<BandaiMotion> bandaiMotions(const std::filesystem::path& shared, int maxFrames);

}  // namespace come::test

// Skips when ../shared or the archive is missing; else binds `dir` to the folder of the clips.
#define COME_REQUIRE_BANDAI_CLIPS(dir)                                                            \
    COME_REQUIRE_SHARED(dir##_archive, "data/bandai-namco/bandai-namco-motion-dataset-1.tar.xz"); \
    const std::filesystem::path dir = ::come::test::extractBandaiClips(dir##_archive)

// Skips when ../shared or its Bandai archives are missing; else binds `var` to
// bandaiMotions(shared, maxFrames).
#define COME_REQUIRE_BANDAI_MOTIONS(var, maxFrames)                                               \
    COME_REQUIRE_SHARED(var##_archive, "data/bandai-namco/bandai-namco-motion-dataset-2.tar.xz"); \
    const std::vector<::come::test::BandaiMotion> var =                                           \
        ::come::test::bandaiMotions(*var##_archive_root, (maxFrames))
