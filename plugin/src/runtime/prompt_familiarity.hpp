#pragma once
// How close a prompt is to what a model was trained on: its nearest training captions (by
// cosine of the text encoder's sentence vectors) and whether the nearest is close enough to
// count as known. What every front end shows in place of a list of unknown words.
#include <string>
#include <vector>

namespace come {

struct CaptionMatch {
    std::string caption;
    float similarity = 0.0f;  // cosine of the sentence vectors, in [-1, 1]
};

struct PromptFamiliarity {
    std::vector<CaptionMatch> nearest;  // most similar first; empty when the model has no list
    bool familiar = true;               // the nearest reaches the model's familiar_similarity
};

// The one wording every front end uses: empty when the prompt is familiar, else
// "nothing like this was in the training data; closest: "CAPTION" (0.41), ...".
std::string unfamiliarPromptWarning(const PromptFamiliarity& familiarity);

}  // namespace come
