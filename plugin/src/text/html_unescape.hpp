#pragma once
// Python's html.unescape (HTML5 named and numeric character references, including the legacy
// names that need no ';' and the browser replacements for invalid numbers), which CLIP's
// basic_clean applies twice.
#include <string>
#include <string_view>

namespace come::text {

std::u32string pythonHtmlUnescape(std::u32string_view text);

}  // namespace come::text
