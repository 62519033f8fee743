// The generated Unicode tables (tools/text/generate_unicode_tables.py) and the Python-compatible
// lowercasing and HTML unescaping built on them.
#include <gtest/gtest.h>

#include "io/utf8.hpp"
#include "text/html_unescape.hpp"
#include "text/unicode_tables.hpp"

namespace {

namespace u = come::text::unicode;

std::string lower(const std::string& s) {
    return come::io::encodeUtf8(u::pythonLower(come::io::decodeUtf8(s)));
}
std::string unescape(const std::string& s) {
    return come::io::encodeUtf8(come::text::pythonHtmlUnescape(come::io::decodeUtf8(s)));
}

TEST(TextUnicode, Categories) {
    for (char32_t c : {U'a', U'Z', U'é', U'ß', U'走', U'る', U'ж', U'ª', U'\u02b0'})
        EXPECT_TRUE(u::isLetter(c)) << uint32_t(c);
    for (char32_t c : {U'1', U'!', U' ', U'\u0301', U'👋', U'_'})
        EXPECT_FALSE(u::isLetter(c)) << uint32_t(c);
    for (char32_t c : {U'0', U'9', U'²', U'½', U'٣', U'Ⅻ'})
        EXPECT_TRUE(u::isNumber(c)) << uint32_t(c);
    for (char32_t c : {U'a', U'.', U'-'}) EXPECT_FALSE(u::isNumber(c)) << uint32_t(c);
    for (char32_t c : {U'\t', U'\n', U'\r', U' ', U'\u0085', U'\u00a0', U'\u2003', U'\u3000'})
        EXPECT_TRUE(u::isRegexSpace(c) && u::isPythonSpace(c)) << uint32_t(c);
    EXPECT_FALSE(u::isRegexSpace(U'\u001c'));
    EXPECT_TRUE(u::isPythonSpace(U'\u001c'));
    EXPECT_FALSE(u::isRegexSpace(U'\u200b'));  // zero-width space is not White_Space
    EXPECT_TRUE(u::matchesIgnoreCase(U's', U'\u017f'));
    EXPECT_FALSE(u::matchesIgnoreCase(U't', U'\u017f'));
}

TEST(TextUnicode, PythonLower) {
    EXPECT_EQ(lower("CAFÉ ÜBER"), "café über");
    EXPECT_EQ(lower("ǅ Ǆ ĀĂ"), "ǆ ǆ āă");  // title case, stride-2 runs
    EXPECT_EQ(lower("İ"), "i\xcc\x87");
    EXPECT_EQ(lower("ΣΑΣ"), "σας");
    EXPECT_EQ(lower("Σ"), "σ");
    EXPECT_EQ(lower("ΑΣ'"), "ας'");  // apostrophe is case-ignorable
    EXPECT_EQ(lower("ΑΣ'Α"), "ασ'α");
    EXPECT_EQ(lower("1Σ"), "1σ");
    EXPECT_EQ(lower("ＡＢＣ Ⓐ"), "ａｂｃ ⓐ");
    EXPECT_EQ(lower("ẞ"), "ß");
}

TEST(TextUnicode, PythonHtmlUnescape) {
    EXPECT_EQ(unescape("a &amp; b"), "a & b");
    EXPECT_EQ(unescape("&amp;amp;"), "&amp;");
    EXPECT_EQ(unescape("&copy 2024 &copy;"), "© 2024 ©");
    EXPECT_EQ(unescape("&ampx"), "&x");
    EXPECT_EQ(unescape("&notin; &noti"), "∉ ¬i");
    EXPECT_EQ(unescape("&#39;&#x27;&#X27"), "'''");
    EXPECT_EQ(unescape("&#0;&#x0d;&#150;"), "\xef\xbf\xbd\r\xe2\x80\x93");
    EXPECT_EQ(unescape("&#xD800; &#x110000; &#xFFFF;x"), "\xef\xbf\xbd \xef\xbf\xbd x");
    EXPECT_EQ(unescape("&#xZ &# &; & &bogus"), "&#xZ &# &; & &bogus");
    EXPECT_EQ(unescape("&NotNestedGreaterGreater;"), "\xe2\xaa\xa2\xcc\xb8");
}

}  // namespace
