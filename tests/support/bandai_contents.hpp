#pragma once
// The Bandai Namco content labels the default model's card claims, for the tests of the checks
// and of the prompt suite (dance is captured under two labels).
#include <string>
#include <vector>

namespace come::test {

inline const std::vector<std::string>& claimedContents() {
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

}  // namespace come::test
