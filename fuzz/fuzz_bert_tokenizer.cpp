// BERT WordPiece tokenizer: the input is both a prompt (for a small fixed vocabulary) and a
// vocabulary file (whose tokenizer then encodes a fixed prompt). Ids always lie in the
// vocabulary, [CLS]/[SEP] frame every tokenization, truncation holds, and every word reported
// unknown is valid UTF-8.
#include "fuzz_support.hpp"
#include "io/utf8.hpp"
#include "text/bert_tokenizer.hpp"

namespace {

using come::text::BertTokenizer;

const BertTokenizer& fixedTokenizer() {
    static const BertTokenizer tok = BertTokenizer::fromVocabText(
        "[PAD]\n[UNK]\n[CLS]\n[SEP]\n[MASK]\na\nperson\nwalk\n##s\n##ing\nforward\n,\n.\n!\n"
        "cafe\n##e\ne\n##\xc3\xa9\n\xe4\xb8\xad\n\xe1\x84\x92\n##\xe1\x85\xa1\nthe\nleft\n",
        "fixed vocabulary");
    return tok;
}

void check(const BertTokenizer& tok, std::string_view prompt, size_t maxLength) {
    std::vector<std::string> unknown;
    const auto ids = tok.tokenize(prompt, maxLength, &unknown);
    if (ids.size() < 2 || ids.size() > maxLength) come::fuzz::broken("length outside 2..maxLength");
    if (ids.front() != tok.clsId() || ids.back() != tok.sepId())
        come::fuzz::broken("not framed by [CLS] and [SEP]");
    for (int32_t id : ids)
        if (id < 0 || id >= tok.vocabSize()) come::fuzz::broken("token id outside the vocabulary");
    for (const auto& w : unknown)
        if (w.empty() || !come::io::isValidUtf8(w)) come::fuzz::broken("bad unknown word");
    for (const auto& w : tok.words(prompt))
        if (w.empty() || !come::io::isValidUtf8(w)) come::fuzz::broken("bad word");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace come;
    const std::string_view input = fuzz::bytes(data, size);
    fuzz::expectOnlyRuntimeErrors([&] { check(fixedTokenizer(), input, 256); });
    fuzz::expectOnlyRuntimeErrors([&] { check(fixedTokenizer(), input, 5); });
    fuzz::expectOnlyRuntimeErrors([&] {
        const auto tok = BertTokenizer::fromVocabText(input, "fuzz vocabulary");
        check(tok, "A person walks forward, then [MASK] turns left! caf\xc3\xa9 \xed\x95\x9c", 64);
    });
    return 0;
}
