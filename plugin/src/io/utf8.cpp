#include "io/utf8.hpp"

#include <stdexcept>

namespace come::io {

namespace {

// Decodes one code point at `i`; returns false (leaving `i`) on an invalid sequence.
bool decodeOne(std::string_view s, size_t& i, char32_t& out) {
    const auto b0 = uint8_t(s[i]);
    if (b0 < 0x80) {
        out = b0;
        ++i;
        return true;
    }
    size_t len = 0;
    char32_t cp = 0, min = 0;
    if ((b0 & 0xe0) == 0xc0) {
        len = 2, cp = b0 & 0x1f, min = 0x80;
    } else if ((b0 & 0xf0) == 0xe0) {
        len = 3, cp = b0 & 0x0f, min = 0x800;
    } else if ((b0 & 0xf8) == 0xf0) {
        len = 4, cp = b0 & 0x07, min = 0x10000;
    } else {
        return false;
    }
    if (s.size() - i < len) return false;
    for (size_t k = 1; k < len; ++k) {
        const auto b = uint8_t(s[i + k]);
        if ((b & 0xc0) != 0x80) return false;
        cp = (cp << 6) | (b & 0x3f);
    }
    if (cp < min || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff)) return false;
    out = cp;
    i += len;
    return true;
}

}  // namespace

bool isValidUtf8(std::string_view bytes) {
    char32_t cp;
    for (size_t i = 0; i < bytes.size();)
        if (!decodeOne(bytes, i, cp)) return false;
    return true;
}

std::u32string decodeUtf8(std::string_view bytes, const std::string& what) {
    std::u32string out;
    out.reserve(bytes.size());
    char32_t cp;
    for (size_t i = 0; i < bytes.size();) {
        if (!decodeOne(bytes, i, cp))
            throw std::runtime_error(what + ": invalid UTF-8 at byte " + std::to_string(i));
        out.push_back(cp);
    }
    return out;
}

std::u32string decodeUtf8Replacing(std::string_view s) {
    std::u32string out;
    out.reserve(s.size());
    size_t i = 0;
    while (i < s.size()) {
        char32_t cp;
        if (decodeOne(s, i, cp)) {
            out.push_back(cp);
            continue;
        }
        // Length and the allowed range of the second byte for this lead byte (Unicode Table 3-7).
        const auto b0 = uint8_t(s[i]);
        size_t len = 0;
        uint8_t lo = 0x80, hi = 0xbf;
        if (b0 >= 0xc2 && b0 <= 0xdf)
            len = 2;
        else if (b0 == 0xe0)
            len = 3, lo = 0xa0;
        else if (b0 >= 0xe1 && b0 <= 0xec)
            len = 3;
        else if (b0 == 0xed)
            len = 3, hi = 0x9f;
        else if (b0 >= 0xee && b0 <= 0xef)
            len = 3;
        else if (b0 == 0xf0)
            len = 4, lo = 0x90;
        else if (b0 >= 0xf1 && b0 <= 0xf3)
            len = 4;
        else if (b0 == 0xf4)
            len = 4, hi = 0x8f;
        size_t consumed = 1;
        while (consumed < len && i + consumed < s.size()) {
            const auto b = uint8_t(s[i + consumed]);
            const bool ok = consumed == 1 ? (b >= lo && b <= hi) : (b >= 0x80 && b <= 0xbf);
            if (!ok) break;
            ++consumed;
        }
        out.push_back(U'\ufffd');
        i += consumed;
    }
    return out;
}

void appendUtf8(std::string& out, char32_t cp) {
    if (cp < 0x80) {
        out.push_back(char(cp));
    } else if (cp < 0x800) {
        out.push_back(char(0xc0 | (cp >> 6)));
        out.push_back(char(0x80 | (cp & 0x3f)));
    } else if (cp < 0x10000) {
        out.push_back(char(0xe0 | (cp >> 12)));
        out.push_back(char(0x80 | ((cp >> 6) & 0x3f)));
        out.push_back(char(0x80 | (cp & 0x3f)));
    } else {
        out.push_back(char(0xf0 | (cp >> 18)));
        out.push_back(char(0x80 | ((cp >> 12) & 0x3f)));
        out.push_back(char(0x80 | ((cp >> 6) & 0x3f)));
        out.push_back(char(0x80 | (cp & 0x3f)));
    }
}

std::string encodeUtf8(std::u32string_view codepoints) {
    std::string out;
    out.reserve(codepoints.size());
    for (char32_t cp : codepoints) appendUtf8(out, cp);
    return out;
}

}  // namespace come::io
