#pragma once
// Strings crossing the ABI: bounded, valid UTF-8, copied out with a size query.
#include <cstdint>
#include <string>

namespace come::abi {

// Reads a NUL-terminated string of at most maxBytes, refusing longer or invalid UTF-8 text.
std::string checkedString(const char* text, size_t maxBytes, const char* field);
// Copies `text` with a NUL into dst (truncated to capacity); returns the bytes needed.
int64_t copyString(const std::string& text, char* dst, int64_t capacity);
bool isValidUtf8(const std::string& text);

}  // namespace come::abi
