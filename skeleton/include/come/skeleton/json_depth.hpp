#pragma once
// JSON parsers recurse once per nesting level, so a hostile file of a million '[' overflows the
// stack before any validation runs. This scan bounds the nesting before a parser sees the text.
#include <string>
#include <string_view>

namespace come {

// Throws std::runtime_error "`what`: JSON nested deeper than N levels (byte B)" when arrays and
// objects nest deeper than `maxDepth`. Brackets inside strings are ignored; the text need not be
// valid JSON otherwise (the parser reports that).
void checkJsonNesting(std::string_view text, int maxDepth, const std::string& what);

}  // namespace come
