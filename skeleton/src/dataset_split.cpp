#include "come/skeleton/dataset_split.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <stdexcept>

namespace come {

namespace {

// Uniform integer in [0, bound) without the modulo bias and without std::uniform_int_distribution
// (whose algorithm differs between standard libraries).
uint64_t uniformBelow(std::mt19937_64& rng, uint64_t bound) {
    const uint64_t limit =
        std::numeric_limits<uint64_t>::max() - std::numeric_limits<uint64_t>::max() % bound;
    uint64_t x;
    do x = rng();
    while (x >= limit);
    return x % bound;
}

void assignGroup(std::vector<std::string> takes, const SplitOptions& options, uint64_t groupSeed,
                 std::map<std::string, Split>& out) {
    std::sort(takes.begin(), takes.end());
    std::mt19937_64 rng(groupSeed);
    for (size_t i = takes.size(); i > 1; --i) std::swap(takes[i - 1], takes[uniformBelow(rng, i)]);
    const int n = static_cast<int>(takes.size());
    int test = static_cast<int>(std::lround(n * options.testFraction));
    int val = static_cast<int>(std::lround(n * options.valFraction));
    if (n >= 3 && options.testFraction > 0.0) test = std::max(test, 1);
    test = std::min(test, n - 1);
    val = std::max(0, std::min(val, n - 1 - test));
    for (int i = 0; i < n; ++i)
        out[takes[i]] = i < test ? Split::Test : i < test + val ? Split::Val : Split::Train;
}

// A stable 64-bit hash (FNV-1a) so a group's shuffle depends on its name, not on map order.
uint64_t hashName(const std::string& s) {
    uint64_t h = 1469598103934665603ull;
    for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
    return h;
}

}  // namespace

const char* splitName(Split split) {
    switch (split) {
        case Split::Train:
            return "train";
        case Split::Val:
            return "val";
        case Split::Test:
            return "test";
    }
    return "?";
}

Split parseSplitName(const std::string& name) {
    if (name == "train") return Split::Train;
    if (name == "val") return Split::Val;
    if (name == "test") return Split::Test;
    throw std::invalid_argument("split: '" + name + "' is not train, val or test");
}

std::map<std::string, Split> splitTakes(const std::vector<SplitTake>& takes,
                                        const SplitOptions& options) {
    const auto fractionOk = [](double f) { return std::isfinite(f) && f >= 0.0 && f < 1.0; };
    if (!fractionOk(options.valFraction) || !fractionOk(options.testFraction) ||
        options.valFraction + options.testFraction >= 1.0)
        throw std::invalid_argument("split fractions must be in [0, 1) with val + test < 1");
    std::map<std::string, std::vector<std::string>> strata, pools;
    std::set<std::string> seen;
    for (const SplitTake& t : takes) {
        if (!seen.insert(t.take).second)
            throw std::invalid_argument("split: take \"" + t.take + "\" listed twice");
        strata[t.stratum].push_back(t.take);
    }
    std::map<std::string, Split> out;
    std::map<std::string, std::string> poolOf;
    for (const SplitTake& t : takes) poolOf[t.take] = t.poolStratum;
    for (auto& [name, members] : strata) {
        if (static_cast<int>(members.size()) >= options.minStratumTakes) {
            assignGroup(members, options, options.seed ^ hashName(name), out);
        } else {
            for (const std::string& take : members) pools[poolOf[take]].push_back(take);
        }
    }
    for (auto& [name, members] : pools)
        assignGroup(members, options, options.seed ^ hashName("pool:" + name), out);
    return out;
}

}  // namespace come
