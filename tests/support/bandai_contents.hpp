#pragma once
// The content labels of both Bandai Namco datasets (their cfg/*_label.txt, without the dataset
// prefix): what the caption table covers and the default model's card claims (dance is captured
// under two labels).
#include <string>
#include <vector>

namespace come::test {

inline const std::vector<std::string>& bandaiContents() {
    static const std::vector<std::string> contents = {"walk",
                                                      "run",
                                                      "dash",
                                                      "walk-back",
                                                      "walk-left",
                                                      "walk-right",
                                                      "walk-turn-left",
                                                      "walk-turn-right",
                                                      "bow",
                                                      "bye",
                                                      "byebye",
                                                      "guide",
                                                      "respond",
                                                      "call",
                                                      "punch",
                                                      "kick",
                                                      "slash",
                                                      "dance-long",
                                                      "dance-short",
                                                      "wave-both-hands",
                                                      "wave-left-hand",
                                                      "wave-right-hand",
                                                      "raise-up-both-hands",
                                                      "raise-up-left-hand",
                                                      "raise-up-right-hand"};
    return contents;
}

// Dataset 2's ten contents, captured in every style with hundreds of takes each; dataset 1's
// other contents have one to fifteen.
inline const std::vector<std::string>& bandaiDataset2Contents() {
    static const std::vector<std::string> contents = {"walk",
                                                      "run",
                                                      "walk-turn-left",
                                                      "walk-turn-right",
                                                      "wave-both-hands",
                                                      "wave-left-hand",
                                                      "wave-right-hand",
                                                      "raise-up-both-hands",
                                                      "raise-up-left-hand",
                                                      "raise-up-right-hand"};
    return contents;
}

}  // namespace come::test
