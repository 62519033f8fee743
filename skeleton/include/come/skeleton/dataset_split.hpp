#pragma once
// Train / val / test splits by take. A take is one capture (one source file); every clip cut
// from it, and its mirrored copy, belongs to the take's split, so no motion is seen in training
// and then tested on. The split is stratified: takes are grouped by stratum (dataset, content,
// style) and each group is shuffled with a seeded generator and cut by the fractions; groups too
// small to give a test take are pooled by (dataset, content) first, so that rare styles still
// land in every split where the content has enough takes. Deterministic on every platform
// (own Fisher-Yates on mt19937_64; std::shuffle is implementation-defined).
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace come {

enum class Split { Train, Val, Test };
const char* splitName(Split split);             // "train", "val", "test"
Split parseSplitName(const std::string& name);  // the inverse; throws std::invalid_argument

struct SplitTake {
    std::string take;         // unique take identity
    std::string stratum;      // e.g. "dataset-2/walk/normal"
    std::string poolStratum;  // coarser pool for small strata, e.g. "dataset-2/walk"
};

struct SplitOptions {
    double valFraction = 0.05;
    double testFraction = 0.15;
    uint64_t seed = 1234;
    int minStratumTakes = 10;  // smaller strata are pooled by poolStratum
};

// Take -> split. Throws std::invalid_argument on duplicate takes or fractions outside
// [0, 1) with val + test < 1. Per group of n takes: test = round(n * test), val = round(n * val),
// with at least one test take when n >= 3 and at least one train take always.
std::map<std::string, Split> splitTakes(const std::vector<SplitTake>& takes,
                                        const SplitOptions& options = {});

}  // namespace come
