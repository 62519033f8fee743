#include "text/html_unescape.hpp"

#include <algorithm>
#include <cstring>

#include "io/utf8.hpp"
#include "text/unicode_tables.hpp"

namespace come::text {

namespace {

using namespace unicode::tables;

const char* findEntity(const std::string& name) {
    const auto* end = kHtmlEntities + kHtmlEntitiesCount;
    const auto* it =
        std::lower_bound(kHtmlEntities, end, name, [](const HtmlEntity& e, const std::string& n) {
            return std::strcmp(e.name, n.c_str()) < 0;
        });
    return it != end && name == it->name ? it->value : nullptr;
}

void appendUtf8Text(std::u32string& out, const char* utf8) {
    out += io::decodeUtf8(utf8, "html entity table");
}

bool isAsciiDigit(char32_t c) {
    return c >= '0' && c <= '9';
}
bool isAsciiHex(char32_t c) {
    return isAsciiDigit(c) || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F');
}
int hexValue(char32_t c) {
    if (isAsciiDigit(c)) return int(c - '0');
    if (c >= 'a' && c <= 'f') return int(c - 'a' + 10);
    return int(c - 'A' + 10);
}

// html._replace_charref for a numeric reference with value `num` (saturated above U+10FFFF).
void appendNumeric(std::u32string& out, uint64_t num) {
    const auto* end = kHtmlInvalidCharrefs + kHtmlInvalidCharrefsCount;
    const auto* it =
        std::lower_bound(kHtmlInvalidCharrefs, end, num,
                         [](const HtmlCharref& r, uint64_t n) { return r.number < n; });
    if (it != end && it->number == num) {
        appendUtf8Text(out, it->value);
        return;
    }
    if ((num >= 0xd800 && num <= 0xdfff) || num > 0x10ffff) {
        out.push_back(U'\ufffd');
        return;
    }
    if (inRanges(kHtmlInvalidCodepoints, kHtmlInvalidCodepointsCount, char32_t(num))) return;
    out.push_back(char32_t(num));
}

bool isNameChar(char32_t c) {
    return c != '\t' && c != '\n' && c != '\f' && c != ' ' && c != '<' && c != '&' && c != '#' &&
           c != ';';
}

}  // namespace

std::u32string pythonHtmlUnescape(std::u32string_view s) {
    if (s.find(U'&') == std::u32string_view::npos) return std::u32string(s);
    std::u32string out;
    out.reserve(s.size());
    size_t i = 0;
    while (i < s.size()) {
        if (s[i] != '&') {
            out.push_back(s[i++]);
            continue;
        }
        // The pattern &(#[0-9]+;?|#[xX][0-9a-fA-F]+;?|[^\t\n\f <&#;]{1,32};?), tried in order.
        size_t j = i + 1;
        if (j < s.size() && s[j] == '#') {
            const bool hex = j + 1 < s.size() && (s[j + 1] == 'x' || s[j + 1] == 'X');
            size_t k = j + 1;
            uint64_t num = 0;
            while (k < s.size() && isAsciiDigit(s[k])) {  // the decimal alternative first
                num = std::min<uint64_t>(num * 10 + uint64_t(s[k] - '0'), 0x7fffffff);
                ++k;
            }
            if (k > j + 1) {
                if (k < s.size() && s[k] == ';') ++k;
                appendNumeric(out, num);
                i = k;
                continue;
            }
            if (hex) {
                k = j + 2;
                while (k < s.size() && isAsciiHex(s[k])) {
                    num = std::min<uint64_t>(num * 16 + uint64_t(hexValue(s[k])), 0x7fffffff);
                    ++k;
                }
                if (k > j + 2) {
                    if (k < s.size() && s[k] == ';') ++k;
                    appendNumeric(out, num);
                    i = k;
                    continue;
                }
            }
            out.push_back(s[i++]);  // no reference here ('#' cannot start a name)
            continue;
        }
        size_t k = j;
        while (k < s.size() && k - j < 32 && isNameChar(s[k])) ++k;
        if (k == j) {
            out.push_back(s[i++]);
            continue;
        }
        if (k < s.size() && s[k] == ';') ++k;
        const std::u32string_view name = s.substr(j, k - j);
        // html._replace_charref: the whole name, else its longest known prefix of at least two
        // characters (the legacy names such as "copy" need no ';').
        bool replaced = false;
        for (size_t len = name.size(); len >= 1 && !replaced; --len) {
            if (len < 2 && len != name.size()) break;
            const auto prefix = name.substr(0, len);
            if (std::any_of(prefix.begin(), prefix.end(), [](char32_t c) { return c >= 0x80; }))
                continue;  // every entity name is ASCII
            if (const char* value = findEntity(io::encodeUtf8(prefix))) {
                appendUtf8Text(out, value);
                out.append(name.substr(len));
                replaced = true;
            }
        }
        if (!replaced) {
            out.push_back('&');
            out.append(name);
        }
        i = k;
    }
    return out;
}

}  // namespace come::text
