#include "come/skeleton/json_depth.hpp"

#include <stdexcept>

namespace come {

void checkJsonNesting(std::string_view text, int maxDepth, const std::string& what) {
    int depth = 0;
    bool inString = false;
    for (size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (inString) {
            if (c == '\\')
                ++i;  // skip the escaped character
            else if (c == '"')
                inString = false;
            continue;
        }
        if (c == '"') {
            inString = true;
        } else if (c == '[' || c == '{') {
            if (++depth > maxDepth)
                throw std::runtime_error(what + ": JSON nested deeper than " +
                                         std::to_string(maxDepth) + " levels (byte " +
                                         std::to_string(i) + ")");
        } else if (c == ']' || c == '}') {
            if (depth > 0) --depth;
        }
    }
}

}  // namespace come
