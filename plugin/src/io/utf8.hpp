#pragma once
// Strict UTF-8 (RFC 3629: shortest form only, no surrogates, at most U+10FFFF) for validating
// outside text, and the code point conversions the text encoders build on.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace come::io {

bool isValidUtf8(std::string_view bytes);
// Decodes valid UTF-8; throws std::runtime_error (prefixed by `what`) on invalid input.
std::u32string decodeUtf8(std::string_view bytes, const std::string& what = "text");
// Decodes any bytes as Python's bytes.decode("utf-8", errors="replace") does: each maximal invalid
// subsequence becomes one U+FFFD.
std::u32string decodeUtf8Replacing(std::string_view bytes);
void appendUtf8(std::string& out, char32_t codepoint);
std::string encodeUtf8(std::u32string_view codepoints);

}  // namespace come::io
