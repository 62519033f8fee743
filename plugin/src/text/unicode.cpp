#include <algorithm>

#include "text/unicode_tables.hpp"

namespace come::text::unicode {

namespace tables {

bool inRanges(const CodepointRange* ranges, size_t count, char32_t c) {
    // The last range starting at or before c decides.
    const auto* end = ranges + count;
    const auto* it = std::upper_bound(
        ranges, end, c, [](char32_t v, const CodepointRange& r) { return v < r.first; });
    return it != ranges && c <= (it - 1)->last;
}

}  // namespace tables

using namespace tables;

bool isLetter(char32_t c) {
    return inRanges(kLetters, kLettersCount, c);
}
bool isNumber(char32_t c) {
    return inRanges(kNumbers, kNumbersCount, c);
}
bool isRegexSpace(char32_t c) {
    return inRanges(kRegexSpaces, kRegexSpacesCount, c);
}
bool isPythonSpace(char32_t c) {
    return inRanges(kPythonSpaces, kPythonSpacesCount, c);
}

namespace {

bool isCaseIgnorable(char32_t c) {
    return inRanges(kCaseIgnorable, kCaseIgnorableCount, c);
}
bool isCased(char32_t c) {
    return inRanges(kCased, kCasedCount, c);
}

void appendLower(std::u32string& out, char32_t c) {
    for (size_t i = 0; i < kLowerSpecialsCount; ++i)
        if (kLowerSpecials[i].from == c) {
            out.append(kLowerSpecials[i].to, size_t(kLowerSpecials[i].count));
            return;
        }
    const auto* end = kLowerRuns + kLowerRunsCount;
    const auto* it = std::upper_bound(kLowerRuns, end, c,
                                      [](char32_t v, const LowerRun& r) { return v < r.first; });
    if (it != kLowerRuns) {
        const auto& run = *(it - 1);
        if (c <= run.last && (c - run.first) % char32_t(run.stride) == 0) {
            out.push_back(char32_t(int64_t(c) + run.delta));
            return;
        }
    }
    out.push_back(c);
}

// CPython's rule: U+03A3 becomes final sigma U+03C2 when a cased letter precedes it and none
// follows it (case-ignorable characters such as apostrophes are skipped both ways).
bool isFinalSigma(std::u32string_view text, size_t i) {
    size_t j = i;
    while (j > 0 && isCaseIgnorable(text[j - 1])) --j;
    if (j == 0 || !isCased(text[j - 1])) return false;
    size_t k = i + 1;
    while (k < text.size() && isCaseIgnorable(text[k])) ++k;
    return k == text.size() || !isCased(text[k]);
}

}  // namespace

std::u32string pythonLower(std::u32string_view text) {
    std::u32string out;
    out.reserve(text.size());
    for (size_t i = 0; i < text.size(); ++i) {
        if (text[i] == U'\u03a3')
            out.push_back(isFinalSigma(text, i) ? U'\u03c2' : U'\u03c3');
        else
            appendLower(out, text[i]);
    }
    return out;
}

bool matchesIgnoreCase(char32_t literal, char32_t c) {
    if (c == literal) return true;
    for (size_t i = 0; i < kCaseVariantsCount; ++i)
        if (kCaseVariants[i].literal == literal && kCaseVariants[i].variant == c) return true;
    return false;
}

}  // namespace come::text::unicode
