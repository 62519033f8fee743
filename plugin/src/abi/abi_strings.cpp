#include "abi/abi_strings.hpp"

#include <string.h>

#include <algorithm>
#include <cstring>

#include "abi/abi_guard.hpp"

namespace come::abi {

bool isValidUtf8(const std::string& text) {
    size_t i = 0;
    const auto* s = reinterpret_cast<const unsigned char*>(text.data());
    while (i < text.size()) {
        const unsigned char c = s[i];
        size_t extra = 0;
        uint32_t cp = 0;
        if (c < 0x80) {
            ++i;
            continue;
        } else if ((c & 0xE0) == 0xC0) {
            extra = 1, cp = c & 0x1F;
        } else if ((c & 0xF0) == 0xE0) {
            extra = 2, cp = c & 0x0F;
        } else if ((c & 0xF8) == 0xF0) {
            extra = 3, cp = c & 0x07;
        } else {
            return false;
        }
        if (i + extra >= text.size()) return false;  // truncated sequence
        for (size_t k = 1; k <= extra; ++k) {
            if ((s[i + k] & 0xC0) != 0x80) return false;
            cp = (cp << 6) | (s[i + k] & 0x3F);
        }
        // Overlong forms, surrogates and code points past U+10FFFF are invalid.
        if ((extra == 1 && cp < 0x80) || (extra == 2 && cp < 0x800) ||
            (extra == 3 && cp < 0x10000) || (cp >= 0xD800 && cp <= 0xDFFF) || cp > 0x10FFFF)
            return false;
        i += extra + 1;
    }
    return true;
}

std::string checkedString(const char* text, size_t maxBytes, const char* field) {
    if (!text) throw AbiError(COME_ERR_ARG, std::string(field) + " is NULL");
    const size_t length = ::strnlen(text, maxBytes + 1);  // never reads past the NUL
    if (length > maxBytes)
        throw AbiError(COME_ERR_ARG, std::string(field) + " is longer than " +
                                         std::to_string(maxBytes) + " bytes");
    std::string s(text, length);
    if (!isValidUtf8(s)) throw AbiError(COME_ERR_ARG, std::string(field) + " is not valid UTF-8");
    return s;
}

int64_t copyString(const std::string& text, char* dst, int64_t capacity) {
    const int64_t needed = static_cast<int64_t>(text.size()) + 1;
    if (dst && capacity > 0) {
        const size_t n = static_cast<size_t>(std::min<int64_t>(capacity - 1, needed - 1));
        std::memcpy(dst, text.data(), n);
        dst[n] = '\0';
    }
    return needed;
}

}  // namespace come::abi
