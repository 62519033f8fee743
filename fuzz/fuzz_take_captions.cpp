// Captions tables of `come import`: the first byte picks JSON (odd) or CSV (even), the rest is
// the table.
#include "come/skeleton/takes_import.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size == 0) return 0;
    const bool json = data[0] & 1;
    come::fuzz::expectOnlyRuntimeErrors([&] {
        std::vector<std::string> problems;
        (void)come::parseTakeCaptions(come::fuzz::bytes(data + 1, size - 1), "fuzz", json,
                                      problems);
    });
    return 0;
}
