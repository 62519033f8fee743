#pragma once
// Decompression of gzip (and zlib) streams with a bound on the output size, for vocabulary files
// such as CLIP's bpe_simple_vocab_16e6.txt.gz.
#include <cstddef>
#include <string>
#include <string_view>

namespace come::io {

// Inflates `compressed` (gzip or zlib header, detected automatically). Throws std::runtime_error
// naming `nameForErrors` when the stream is corrupt, truncated, followed by garbage, or would
// inflate to more than `maxBytes`.
std::string gunzip(std::string_view compressed, const std::string& nameForErrors, size_t maxBytes);

}  // namespace come::io
