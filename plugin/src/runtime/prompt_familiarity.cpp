#include "runtime/prompt_familiarity.hpp"

#include <cstdio>

namespace come {

std::string unfamiliarPromptWarning(const PromptFamiliarity& familiarity) {
    if (familiarity.familiar || familiarity.nearest.empty()) return "";
    std::string out = "nothing like this was in the training data; closest:";
    for (size_t i = 0; i < familiarity.nearest.size(); ++i) {
        char similarity[32];
        std::snprintf(similarity, sizeof similarity, " (%.2f)", familiarity.nearest[i].similarity);
        out += (i ? ", \"" : " \"") + familiarity.nearest[i].caption + "\"" + similarity;
    }
    return out;
}

}  // namespace come
