#pragma once
// A few real Bandai Namco BVH clips for the tests, extracted once from the shared archive into
// the build tree (the stamp makes later runs free; the rename makes parallel runs safe).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace come::test {

// The clips every BVH test uses (dataset 1: walk, bow, kick).
const std::vector<std::string>& bandaiClipNames();

// Extracts the clips from `archive` (once) and returns the folder holding `<name>.bvh`; throws
// std::runtime_error when tar fails.
std::filesystem::path extractBandaiClips(const std::filesystem::path& archive);

}  // namespace come::test

// Skips when ../shared or the archive is missing; else binds `dir` to the folder of the clips.
#define COME_REQUIRE_BANDAI_CLIPS(dir)                                                            \
    COME_REQUIRE_SHARED(dir##_archive, "data/bandai-namco/bandai-namco-motion-dataset-1.tar.xz"); \
    const std::filesystem::path dir = ::come::test::extractBandaiClips(dir##_archive)
