// Caption tables: parse and validate, then compose and tag a sentence as the importer does.
#include "come/skeleton/captions.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace come;
    fuzz::expectOnlyRuntimeErrors([&] {
        const CaptionTable table = parseCaptionTable(fuzz::bytes(data, size), "fuzz.json");
        if (table.contents.empty() || table.styles.empty()) return;
        const auto sentences = composeCaptions(table, table.contents.begin()->first,
                                               table.styles.begin()->first, int(size % 7));
        for (const auto& s : sentences) (void)captionLine(s, posTags(table, s));
    });
    return 0;
}
