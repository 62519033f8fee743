// The default text encoder's vocabulary file (load: bounded read, depth-limited JSON, fromJson)
// and its word splitting / normalisation, with the input read as a prompt too.
#include "fuzz_support.hpp"
#include "text/word_vocabulary.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace come;
    using text::WordVocabulary;
    const std::string_view input = fuzz::bytes(data, size);
    static const WordVocabulary fixed =
        WordVocabulary::fromKeys({"a", "person", "walk", "forward", "wave", "hand", "right"});
    fuzz::expectOnlyRuntimeErrors([&] {
        const auto encoded = fixed.encode(input);
        if (encoded.ids.size() != encoded.words.size()) fuzz::broken("one id per word broken");
        for (const auto& w : encoded.words) (void)WordVocabulary::normalizeWord(w);
    });
    fuzz::expectOnlyRuntimeErrors([&] {
        const auto vocab = WordVocabulary::load(fuzz::writeInput(input, "vocabulary.json"));
        // Specials map to <unk> by design (idOf never returns padding or <bos>).
        for (int32_t id = WordVocabulary::kNumSpecial; id < vocab.size(); ++id)
            if (vocab.idOf(vocab.token(id)) != id) fuzz::broken("vocabulary ids are not unique");
        (void)vocab.encode("a person walks forward");
    });
    return 0;
}
