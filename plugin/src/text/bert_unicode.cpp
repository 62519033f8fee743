#include "text/bert_unicode.hpp"

#include <algorithm>

namespace come::text::bert_unicode {

using namespace tables;
using unicode::tables::inRanges;

bool isControl(char32_t c) {
    return inRanges(kBertControl, kBertControlCount, c);
}
bool isCleanSpace(char32_t c) {
    return c == U' ' || inRanges(kBertCleanSpace, kBertCleanSpaceCount, c);
}
bool isCjkIdeograph(char32_t c) {
    return inRanges(kBertCjk, kBertCjkCount, c);
}
bool isSplitSpace(char32_t c) {
    return inRanges(kBertSplitSpace, kBertSplitSpaceCount, c);
}
bool isPunctuation(char32_t c) {
    return inRanges(kBertPunctuation, kBertPunctuationCount, c);
}

namespace {

uint8_t combiningClass(char32_t c) {
    const auto* end = kCombiningClasses + kCombiningClassesCount;
    const auto* it = std::upper_bound(
        kCombiningClasses, end, c, [](char32_t v, const CombiningRun& r) { return v < r.first; });
    if (it == kCombiningClasses || c > (it - 1)->last) return 0;
    return (it - 1)->combiningClass;
}

// Appends the mapping of c from `table`, or c itself; returns whether c was mapped.
bool appendMapped(std::u32string& out, char32_t c, const Mapping* table, size_t count,
                  const char32_t* codepoints) {
    const auto* end = table + count;
    const auto* it =
        std::lower_bound(table, end, c, [](const Mapping& m, char32_t v) { return m.from < v; });
    if (it == end || it->from != c) return false;
    out.append(codepoints + it->offset, it->count);
    return true;
}

// Hangul syllables (Unicode 3.12): L V (T) jamo by arithmetic.
constexpr char32_t kSBase = 0xAC00, kLBase = 0x1100, kVBase = 0x1161, kTBase = 0x11A7;
constexpr char32_t kTCount = 28, kNCount = 21 * kTCount, kSCount = 11172;

}  // namespace

std::u32string stripAccents(std::u32string_view text) {
    std::u32string out;
    out.reserve(text.size());
    for (char32_t c : text) {
        if (c >= kSBase && c < kSBase + kSCount) {
            const char32_t s = c - kSBase;
            out.push_back(kLBase + s / kNCount);
            out.push_back(kVBase + (s % kNCount) / kTCount);
            if (s % kTCount) out.push_back(kTBase + s % kTCount);
        } else if (!inRanges(kBertStripDrops, kBertStripDropsCount, c) &&
                   !appendMapped(out, c, kStripAccents, kStripAccentsCount,
                                 kStripAccentsCodepoints)) {
            out.push_back(c);
        }
    }
    // NFD's canonical ordering for the marks that remain: runs of non-starters sorted stably.
    for (size_t i = 0; i < out.size();) {
        if (combiningClass(out[i]) == 0) {
            ++i;
            continue;
        }
        size_t j = i;
        while (j < out.size() && combiningClass(out[j]) != 0) ++j;
        std::stable_sort(
            out.begin() + std::ptrdiff_t(i), out.begin() + std::ptrdiff_t(j),
            [](char32_t a, char32_t b) { return combiningClass(a) < combiningClass(b); });
        i = j;
    }
    return out;
}

std::u32string lowercase(std::u32string_view text) {
    std::u32string out;
    out.reserve(text.size());
    for (char32_t c : text)
        if (!appendMapped(out, c, kLowercase, kLowercaseCount, kLowercaseCodepoints))
            out.push_back(c);
    return out;
}

}  // namespace come::text::bert_unicode
