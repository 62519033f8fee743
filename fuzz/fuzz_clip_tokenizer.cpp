// CLIP BPE tokenizer: the input is both a prompt (for a small fixed merge table) and a merges
// file (whose tokenizer then encodes a fixed prompt). Ids always lie in the vocabulary and
// decode back.
#include <algorithm>

#include "fuzz_support.hpp"
#include "text/clip_tokenizer.hpp"

namespace {

using come::text::ClipTokenizer;

const ClipTokenizer& fixedTokenizer() {
    static const ClipTokenizer tok = ClipTokenizer::fromMergesText(
        "#version: 0.2\ni n\nt h\na n\nr e\na r\ne r\nth e</w>\nin g</w>\no u\nw a\nl k\n"
        "wa lk\nwal k\ne s</w>\na </w>\np e\nr s\no n</w>\npe rs\npers on</w>\nh a\nn d\n"
        "ha nd</w>\n\xc4\xa0 a\n",
        "fixed merges", 23);
    return tok;
}

void checkIds(const ClipTokenizer& tok, const std::vector<int32_t>& ids) {
    for (int32_t id : ids)
        if (id < 0 || id >= tok.vocabSize()) come::fuzz::broken("token id outside the vocabulary");
    (void)tok.decode(ids);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace come;
    const std::string_view input = fuzz::bytes(data, size);
    const ClipTokenizer& fixed = fixedTokenizer();
    fuzz::expectOnlyRuntimeErrors([&] {
        const auto ids = fixed.tokenize(input, 77, true);
        if (ids.size() != 77) fuzz::broken("tokenize did not pad to the context length");
        checkIds(fixed, ids);
        checkIds(fixed, fixed.encode(input));
    });
    fuzz::expectOnlyRuntimeErrors([&] {
        const int lines = int(std::count(input.begin(), input.end(), '\n'));
        const auto tok = ClipTokenizer::fromMergesText(input, "fuzz merges", std::min(lines, 512));
        checkIds(tok, tok.tokenize("a person walks forward &amp; waves the right hand", 77, true));
    });
    return 0;
}
